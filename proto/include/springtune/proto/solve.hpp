// A validated task, solved into its result document: the one path that `springtune solve` and
// the daemon's worker processes both take, so that a job's result equals the in-process solve.
// For an `optimize` task the trajectory first (with progress and a stop request), then its
// springs and the best sinusoid's.
#pragma once

#include <functional>
#include <nlohmann/json.hpp>
#include <optional>

#include "springtune/core/trajectory_optimizer.hpp"
#include "springtune/proto/error.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {

struct SolveOutcome {
  std::optional<nlohmann::json> result;  // the result document, when solved
  std::optional<Error> error;            // else what went wrong
  bool task_at_fault = false;            // the error is the task's (infeasible), not the solver's
};

// Never throws: solver exceptions come back as a "solver_failed" error. on_iteration may be
// empty; returning false from it stops an optimisation (the result then says "stopped").
SolveOutcome SolveTask(const Task& task,
                       const std::function<bool(const IterationInfo&)>& on_iteration = {});

}  // namespace springtune::proto
