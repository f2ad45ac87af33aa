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

#include "output_format.hpp"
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
    "  solve [--progress] [--format F] TASK.json\n"
    "                    solve the task in TASK.json (- reads standard input) and print the\n"
    "                    result on standard output; for an optimize task, --progress prints\n"
    "                    one line per optimiser iteration on standard error (as submit --wait)\n"
    "  help              print this text\n"
    "\n"
    "commands against a springtuned daemon:\n"
    "  submit TASK.json [--wait] [--idempotency-key KEY]\n"
    "                    queue the task (- reads standard input) and print {\"id\", \"status\"};\n"
    "                    with --wait, follow the job and print its result document instead,\n"
    "                    as solve does; the same KEY again returns the same job\n"
    "  status ID         print the job document (status, progress, result or error)\n"
    "  result ID [--format F]\n"
    "                    print the result of a succeeded job\n"
    "  task ID           print the task document of job ID exactly as it was submitted\n"
    "  cancel ID         cancel a queued or running job and print {\"id\", \"status\"}\n"
    "  list [--limit N] [--before ID] [--format F]\n"
    "                    print a page of jobs, newest first (local times; failed jobs marked);\n"
    "                    as JSON {\"jobs\": [...], \"next\": ID}: pass next as --before\n"
    "  watch ID          follow the job until it ends and print its final state\n"
    "  health            print the daemon's health; exit 1 unless it takes work\n"
    "  drivers           print the connected arm drivers\n"
    "  dispatch ID --driver NAME [--cycles N] [--springs S] [--wait]\n"
    "                    run the motor reference of succeeded job ID on that arm N times\n"
    "                    (default 1) and print {\"execution\", \"status\"}; with --wait, print\n"
    "                    the execution once it has ended (exit 1: refused, aborted). S: optimal\n"
    "                    (default), rigid, stiffness_min, stiffness_max, catalogue, or a JSON\n"
    "                    array [K1, K2] (PEA: [{\"stiffness\": K, \"preload\": Q}, ...])\n"
    "  execution EID [--format F]\n"
    "                    print the execution (status, reason, springs, measured vs predicted)\n"
    "  executions ID     the executions of job ID, newest first (Table IV from one job)\n"
    "  telemetry EID [--csv]\n"
    "                    the execution's telemetry: measured q, theta, current beside the\n"
    "                    reference q_d, theta_d, tau_d and the torque tau\n"
    "  submit --wait and watch show the progress on standard error: one line redrawn in place\n"
    "  on a terminal, one line per event otherwise.\n"
    "\n"
    "--format F: json, summary or csv (the trajectory samples of a result, with a header\n"
    "t,q1..qn,qd1..,qdd1..,theta1..,tau1..). Default: summary on a terminal, json otherwise.\n"
    "\n"
    "options of the daemon commands (before or after the command):\n"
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

// The options that may come before the command (`springtune --server URL list`), moved after
// it, where each command reads them.
std::vector<std::string> CommandFirst(std::vector<std::string> args) {
  std::vector<std::string> global;
  std::size_t i = 0;
  while (i < args.size()) {
    const std::string& arg = args[i];
    const bool valued = arg == "--server" || arg == "--token" || arg == "--format";
    const bool joined = arg.rfind("--server=", 0) == 0 || arg.rfind("--token=", 0) == 0 ||
                        arg.rfind("--format=", 0) == 0;
    if (valued && i + 1 < args.size()) {
      global.push_back(args[i]);
      global.push_back(args[i + 1]);
      i += 2;
    } else if (joined) {
      global.push_back(args[i]);
      i += 1;
    } else {
      break;
    }
  }
  if (global.empty() || i >= args.size()) return args;
  std::vector<std::string> out = {args[i]};
  out.insert(out.end(), global.begin(), global.end());
  out.insert(out.end(), args.begin() + static_cast<std::ptrdiff_t>(i) + 1, args.end());
  return out;
}

int main(int argc, char** argv) {
  const std::vector<std::string> args = CommandFirst({argv + 1, argv + argc});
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
      } else if (args[i] == "--format" || args[i].rfind("--format=", 0) == 0) {
        const bool joined = args[i] != "--format";
        if (!joined && i + 1 >= args.size()) return UsageError("--format needs a value");
        const std::string value = joined ? args[i].substr(9) : args[++i];
        flags.format = springtune::client::ParseOutputFormat(value);
        if (!flags.format) return UsageError("--format needs json, summary or csv");
      } else if (args[i].size() > 1 && args[i][0] == '-') {
        return UsageError("unknown option \"" + args[i] + "\" of solve");
      } else {
        files.push_back(args[i]);
      }
    }
    if (files.size() != 1) {
      return UsageError("solve takes exactly one task file (or - for stdin)");
    }
    if (!flags.format && isatty(STDOUT_FILENO) == 1) {
      flags.format = springtune::client::OutputFormat::kSummary;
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
    const springtune::client::RemoteIo io{stdin,
                                          std::cout,
                                          std::cerr,
                                          terminal,
                                          terminal ? TerminalColumns() : 80,
                                          isatty(STDOUT_FILENO) == 1};
    return springtune::client::RunRemote(*parsed, io);
  }
  std::string why = "unknown command \"" + command + "\"";
  if (const auto guess =
          springtune::client::DidYouMean(command, springtune::client::CommandNames())) {
    why += "; did you mean \"" + *guess + "\"?";
  }
  // A short answer: the whole usage would bury the one line that matters.
  std::cerr << "springtune: " << why << " (springtune help lists the commands)\n";
  return springtune::client::kExitInvalid;
}
