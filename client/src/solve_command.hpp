// `springtune solve [--progress] TASK.json | -`: read a task document, solve it in this process
// (the stiffness problem, and for an `optimize` task first the trajectory) and print the result
// document (contract.md "Programs"). Errors are error documents on stderr; the exit code says
// whose fault it was: 2 the task (or the file; also a task that cannot be met, "infeasible"),
// 1 the solver.
#pragma once

#include <cstdio>
#include <optional>
#include <ostream>
#include <string>

#include "output_format.hpp"
#include "springtune/proto/error.hpp"

namespace springtune::client {

inline constexpr int kExitOk = 0;
inline constexpr int kExitSolverFailed = 1;
inline constexpr int kExitInvalid = 2;

struct SolveFlags {
  // One line per optimiser iteration on `err`, as `submit --wait` prints a progress event:
  // "harmonics H iteration I objective X infeasibility Y".
  bool progress = false;
  std::optional<OutputFormat> format;  // unset: JSON
};

// `source` is a file name, or "-" for `input` (stdin in the CLI).
int RunSolve(const std::string& source, std::FILE* input, std::ostream& out, std::ostream& err,
             const SolveFlags& flags = {});

// The text of the task file `source`, or of `input` for "-" (`springtune submit` reads its
// task the same way), with a robot's "urdf_file" inlined (relative to the task file's folder);
// nullopt with *error set (io_error "cannot read NAME: REASON", or the urdf_file's problem at
// /robot/urdf_file) when it cannot be read.
std::optional<std::string> ReadTaskText(const std::string& source, std::FILE* input,
                                        proto::Error* error);

}  // namespace springtune::client
