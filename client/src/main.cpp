// The springtune command line (contract.md "Programs"): `springtune solve` solves a task in this
// process (solve_command.hpp); submit, status, result, cancel, list, watch and health talk to
// a springtuned daemon (remote_commands.hpp). This file only dispatches and reads the
// environment (SPRINGTUNE_SERVER, SPRINGTUNE_TOKEN, the terminal on standard error).
#include <sys/ioctl.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "remote_commands.hpp"
#include "solve_command.hpp"

#ifndef SPRINGTUNE_VERSION
#define SPRINGTUNE_VERSION "unknown"
#endif

namespace {

constexpr const char* kUsage =
    "usage: springtune <command> [arguments]\n"
    "\n"
    "commands, in this process:\n"
    "  solve [--progress] TASK.json\n"
    "                    solve the task in TASK.json (- reads standard input) and print the\n"
    "                    result document on standard output; for an optimize task,\n"
    "                    --progress prints one line per optimiser iteration on standard error\n"
    "  help              print this text\n"
    "\n"
    "commands against a springtuned daemon:\n"
    "  submit TASK.json [--wait] [--idempotency-key KEY]\n"
    "                    queue the task (- reads standard input) and print {\"id\", \"status\"};\n"
    "                    with --wait, follow the job and print its result document instead,\n"
    "                    as solve does; the same KEY again returns the same job\n"
    "  status ID         print the job document (status, progress, result or error)\n"
    "  result ID         print the result document of a succeeded job\n"
    "  cancel ID         cancel a queued or running job and print {\"id\", \"status\"}\n"
    "  list [--limit N] [--before ID]\n"
    "                    print a page of jobs, newest first: {\"jobs\": [...], \"next\": ID};\n"
    "                    pass next as --before for the following page\n"
    "  watch ID          follow the job until it ends and print its final state\n"
    "  health            print the daemon's health; exit 1 unless it takes work\n"
    "  drivers           print the connected arm drivers\n"
    "  dispatch ID --driver NAME [--cycles N] [--wait]\n"
    "                    run the motor reference of succeeded job ID on that arm N times\n"
    "                    (default 1) and print {\"execution\", \"status\"}; with --wait, print\n"
    "                    the execution document once it has ended (exit 1: refused, aborted)\n"
    "  execution EID     print the execution document (status, reason, measured vs predicted)\n"
    "  submit --wait and watch show the progress on standard error: one line redrawn in place\n"
    "  on a terminal, one line per event otherwise.\n"
    "\n"
    "options of the daemon commands:\n"
    "  --server URL      the daemon, http://HOST:PORT (plain http only); default\n"
    "                    $SPRINGTUNE_SERVER, else http://127.0.0.1:8080\n"
    "  --token TOKEN     the bearer token; default $SPRINGTUNE_TOKEN, which other users\n"
    "                    cannot read in the process list as they can an argument\n"
    "\n"
    "options:\n"
    "  -h, --help        print this text\n"
    "  --version         print the version\n"
    "\n"
    "exit status: 0 success; 2 invalid or infeasible task (for the daemon commands: answered\n"
    "400 or 413, or the job failed as infeasible), unreadable file or bad usage; 1 the solver\n"
    "or the job failed or was cancelled, or the daemon or the connection gave an error; 3 the\n"
    "job of `result` has not finished yet.\n"
    "Errors are printed on standard error as {\"error\": {\"code\", \"message\", \"path\"}}.\n"
    "The task and result documents are described in proto/README.md, the daemon's API in\n"
    "server/API.md.\n";

int UsageError(const std::string& what) {
  std::cerr << "springtune: " << what << "\n\n" << kUsage;
  return springtune::client::kExitInvalid;
}

std::string Environment(const char* name) {
  const char* value = std::getenv(name);
  return value == nullptr ? std::string() : std::string(value);
}

std::size_t TerminalColumns() {
  winsize size{};
  if (ioctl(STDERR_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) return UsageError("no command given");
  const std::string& command = args[0];
  if (command == "help" || command == "--help" || command == "-h") {
    std::cout << kUsage;
    return springtune::client::kExitOk;
  }
  if (command == "--version") {
    std::cout << "springtune " << SPRINGTUNE_VERSION << "\n";
    return springtune::client::kExitOk;
  }
  if (command == "solve") {
    if (args.size() == 2 && (args[1] == "--help" || args[1] == "-h")) {
      std::cout << kUsage;
      return springtune::client::kExitOk;
    }
    springtune::client::SolveFlags flags;
    std::vector<std::string> files;
    for (std::size_t i = 1; i < args.size(); ++i) {
      if (args[i] == "--progress") {
        flags.progress = true;
      } else if (args[i].size() > 1 && args[i][0] == '-') {
        return UsageError("unknown option \"" + args[i] + "\" of solve");
      } else {
        files.push_back(args[i]);
      }
    }
    if (files.size() != 1) {
      return UsageError("solve takes exactly one task file (or - for stdin)");
    }
    return springtune::client::RunSolve(files[0], stdin, std::cout, std::cerr, flags);
  }
  if (springtune::client::IsRemoteCommand(command)) {
    std::string why;
    const auto parsed = springtune::client::ParseRemoteArgs(args, Environment("SPRINGTUNE_SERVER"),
                                                            Environment("SPRINGTUNE_TOKEN"), &why);
    if (!parsed) return UsageError(why);
    if (parsed->help) {
      std::cout << kUsage;
      return springtune::client::kExitOk;
    }
    const bool terminal = isatty(STDERR_FILENO) == 1;
    const springtune::client::RemoteIo io{stdin, std::cout, std::cerr, terminal,
                                          terminal ? TerminalColumns() : 80};
    return springtune::client::RunRemote(*parsed, io);
  }
  return UsageError("unknown command \"" + command + "\"");
}
