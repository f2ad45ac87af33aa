// `springtune solve TASK.json | -`: read a task document, solve the stiffness problem in this
// process and print the result document (contract.md "Programs"). Errors are error documents on
// stderr; the exit code says whose fault it was: 2 the task (or the file), 1 the solver.
#pragma once

#include <cstdio>
#include <ostream>
#include <string>

namespace springtune::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitSolverFailed = 1;
inline constexpr int kExitInvalid = 2;

// `source` is a file name, or "-" for `input` (stdin in the CLI).
int RunSolve(const std::string& source, std::FILE* input, std::ostream& out, std::ostream& err);

}  // namespace springtune::client
