// The springtune command line. For now one command: `springtune solve [--progress] TASK.json | -`
// solves a task in this process (contract.md "Programs"); the daemon commands (submit, status,
// result, cancel) come with the server.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "solve_command.hpp"

#ifndef SPRINGTUNE_VERSION
#define SPRINGTUNE_VERSION "unknown"
#endif

namespace {

constexpr const char* kUsage =
    "usage: springtune <command> [arguments]\n"
    "\n"
    "commands:\n"
    "  solve [--progress] TASK.json\n"
    "                    solve the task in TASK.json (- reads standard input) and print the\n"
    "                    result document on standard output; for an optimize task,\n"
    "                    --progress prints one line per optimiser iteration on standard error\n"
    "  help              print this text\n"
    "\n"
    "options:\n"
    "  -h, --help        print this text\n"
    "  --version         print the version\n"
    "\n"
    "exit status: 0 solved; 2 invalid or infeasible task, unreadable file or bad usage; 1 the\n"
    "solver failed.\n"
    "Errors are printed on standard error as {\"error\": {\"code\", \"message\", \"path\"}}.\n"
    "The task and result documents are described in proto/README.md.\n";

int UsageError(const std::string& what) {
  std::cerr << "springtune: " << what << "\n\n" << kUsage;
  return springtune::client::kExitInvalid;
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
  return UsageError("unknown command \"" + command + "\"");
}
