// The harmonic continuation of the trajectory optimiser (trajectory_optimizer.hpp): the best
// sinusoid through the waypoints first, then stages of more harmonics (3, 7, 15, …), each from
// the last one's optimum, until the next count cannot pay; then the best stage polished on the
// converged grid. A stage is trajectory_stage.hpp's.
#pragma once

#include <chrono>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/trajectory_optimizer.hpp"

namespace springtune::internal {

// The constraint violation up to which a trajectory counts as meeting the constraints.
constexpr double kFeasibilityTolerance = 1e-6;

// Optimises the trajectory through the resolved waypoints `wps` (ResolveWaypoints) until
// `deadline`. Fills *result but for summary.time_ms; the inputs are validated by the caller.
void ContinueHarmonics(const RobotModel& arm, const Actuation& act, CostIndex index,
                       const TrajectoryTask& task, const std::vector<Waypoint>& wps,
                       const OptimizeOptions& options,
                       std::chrono::steady_clock::time_point deadline, OptimizeResult* result);

}  // namespace springtune::internal
