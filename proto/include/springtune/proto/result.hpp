// The result document (contract.md "Result document", every field in proto/README.md) built
// from the stiffness solution and the sampled trajectory. Numbers that are not finite (an
// unbounded or rigid stiffness, JT without motor data) become null: the document is always
// valid JSON, and null reads as "not applicable / unbounded" everywhere in it.
#pragma once

#include <nlohmann/json.hpp>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
#include "springtune/proto/error.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {

// The whole result of a stiffness task; solve_time_ms goes to solver.time_ms.
nlohmann::json ResultDocument(const Task& task, const springtune::StiffnessSolution& solution,
                              const springtune::TrajectorySamples& samples, double solve_time_ms);

// What an `optimize` task adds: the optimiser's result (its trajectory is the one `solution`
// and `samples` were computed on) and the stiffness solution of its best sinusoid.
struct OptimizeOutcome {
  const springtune::OptimizeResult* result = nullptr;
  // Of result->sinusoid; null when result->has_sinusoid is false.
  const springtune::StiffnessSolution* sinusoid = nullptr;
};

// The result of an optimize task: the stiffness document of the optimised trajectory plus the
// `sinusoid` comparison entry, the optimiser's `solver` block and the `fourier` series of the
// trajectory (proto/README.md). solve_time_ms is the whole solve (optimiser and springs). With
// optimize.result null this is the stiffness document above.
nlohmann::json ResultDocument(const Task& task, const springtune::StiffnessSolution& solution,
                              const springtune::TrajectorySamples& samples, double solve_time_ms,
                              const OptimizeOutcome& optimize);

// The error of an optimisation that found nothing usable (!summary.usable()): "infeasible" when
// the task cannot be met (status kInfeasible; path /trajectory/optimize/waypoints/i when the
// message names waypoint i of the task, else /trajectory/optimize), else "solver_failed" (no
// path).
Error OptimizeError(const Task& task, const springtune::OptimizeSummary& summary);

// A trajectory as the task document's `fourier` object: {period, joints: [{offset, cos, sin}]}.
nlohmann::json FourierDocument(const springtune::FourierTrajectory& trajectory);

// Pieces of the document, shared with the daemon's progress reports.
nlohmann::json NumberOrNull(double value);
nlohmann::json IndicesDocument(const springtune::IndexSet& indices);

}  // namespace springtune::proto
