// The springtune command line. For now one command: `springtune solve TASK.json | -` solves a
// stiffness task in this process (contract.md "Programs"); the daemon commands (submit, status,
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
    "  solve TASK.json   solve the stiffness task in TASK.json (- reads standard input) and\n"
    "                    print the result document on standard output\n"
    "  help              print this text\n"
    "\n"
    "options:\n"
    "  -h, --help        print this text\n"
    "  --version         print the version\n"
    "\n"
    "exit status: 0 solved; 2 invalid task, unreadable file or bad usage; 1 the solver failed.\n"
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
    if (args.size() != 2) {
      return UsageError("solve takes exactly one argument, the task file (or - for stdin)");
    }
    return springtune::client::RunSolve(args[1], stdin, std::cout, std::cerr);
  }
  return UsageError("unknown command \"" + command + "\"");
}
