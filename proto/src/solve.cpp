// Solving a validated task into its result document (solve.hpp).
#include "springtune/proto/solve.hpp"

#include <algorithm>
#include <chrono>
#include <exception>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/result.hpp"

namespace springtune::proto {
namespace {

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

SolveOutcome SolveGiven(const Task& task) {
  const auto start = std::chrono::steady_clock::now();
  const StiffnessSolution solution = SolveStiffness(task.robot, task.actuation, task.index,
                                                    task.trajectory, task.stiffness_options);
  const TrajectorySamples samples = SampleSolution(task.robot, task.actuation, task.trajectory,
                                                   solution.springs, task.output_samples);
  SolveOutcome out;
  out.result = ResultDocument(task, solution, samples, MillisecondsSince(start));
  return out;
}

// The trajectory first, then its springs (and the best sinusoid's, for the comparison).
SolveOutcome SolveOptimize(const Task& task,
                           const std::function<bool(const IterationInfo&)>& on_iteration) {
  const auto start = std::chrono::steady_clock::now();
  OptimizeOptions options = task.optimize_options;
  options.on_iteration = on_iteration;
  const OptimizeResult result =
      OptimizeTrajectory(task.robot, task.actuation, task.index, task.optimize_task, options);
  SolveOutcome out;
  if (!result.summary.usable()) {
    out.error = OptimizeError(task, result.summary);
    out.task_at_fault = out.error->code == "infeasible";
    return out;
  }
  // solver.time_limit is for the whole solve: the springs get what the optimiser left (at
  // least their first grid), and no more than integration.time_limit.
  StiffnessOptions springs = task.stiffness_options;
  auto left = [&] {
    const double spent = MillisecondsSince(start) * 1e-3;
    const double own = task.stiffness_options.time_limit_s;
    return std::clamp(options.time_limit_s - spent, 1e-9, own > 0.0 ? own : 86400.0);
  };
  springs.time_limit_s = left();
  const StiffnessSolution solution =
      SolveStiffness(task.robot, task.actuation, task.index, result.trajectory, springs);
  std::optional<StiffnessSolution> sinusoid;
  if (result.has_sinusoid) {
    springs.time_limit_s = left();
    sinusoid = SolveStiffness(task.robot, task.actuation, task.index, result.sinusoid, springs);
  }
  const TrajectorySamples samples = SampleSolution(task.robot, task.actuation, result.trajectory,
                                                   solution.springs, task.output_samples);
  const OptimizeOutcome outcome{&result, sinusoid ? &*sinusoid : nullptr};
  out.result = ResultDocument(task, solution, samples, MillisecondsSince(start), outcome);
  return out;
}

}  // namespace

SolveOutcome SolveTask(const Task& task,
                       const std::function<bool(const IterationInfo&)>& on_iteration) {
  try {
    if (task.kind == Task::Kind::kOptimize) return SolveOptimize(task, on_iteration);
    return SolveGiven(task);
  } catch (const std::exception& e) {
    SolveOutcome out;
    out.error = Error{"solver_failed", e.what(), ""};
    return out;
  } catch (...) {
    SolveOutcome out;
    out.error = Error{"solver_failed", "the solver failed", ""};
    return out;
  }
}

}  // namespace springtune::proto
