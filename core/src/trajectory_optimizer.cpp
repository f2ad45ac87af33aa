// The trajectory and spring co-optimisation (trajectory_optimizer.hpp): the public entry. It
// checks the inputs and resolves the waypoints (waypoint_resolution.cpp); the harmonic
// continuation (harmonic_continuation.cpp) optimises on the NLP of trajectory_nlp.hpp.
#include "springtune/core/trajectory_optimizer.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "harmonic_continuation.hpp"

namespace springtune {
namespace {

using internal::kFeasibilityTolerance;
using Clock = std::chrono::steady_clock;

}  // namespace

std::string OptimizeOptions::Validate() const {
  if (harmonics < 0 || harmonics > 50) return "harmonics must be 0 (automatic) or in [1, 50]";
  if (max_harmonics < 1 || max_harmonics > 50) return "max_harmonics must be in [1, 50]";
  if (!(min_improvement > 0.0 && min_improvement < 1.0)) return "min_improvement must be in (0, 1)";
  if (max_iterations < 1 || max_iterations > 100000) return "max_iterations must be in [1, 100000]";
  if (!(tolerance >= 1e-12 && tolerance <= 1e-2)) return "tolerance must be in [1e-12, 1e-2]";
  if (!(time_limit_s > 0.0 && time_limit_s <= 86400.0)) return "time_limit must be in (0, 86400] s";
  if (samples != 0 && (samples < 16 || samples > 65536))
    return "samples must be 0 or in [16, 65536]";
  return "";
}

const char* ToString(OptimizeStatus status) {
  switch (status) {
    case OptimizeStatus::kSolved:
      return "solved";
    case OptimizeStatus::kAcceptable:
      return "acceptable";
    case OptimizeStatus::kIterationLimit:
      return "iteration_limit";
    case OptimizeStatus::kTimeLimit:
      return "time_limit";
    case OptimizeStatus::kStopped:
      return "stopped";
    case OptimizeStatus::kInfeasible:
      return "infeasible";
    case OptimizeStatus::kFailed:
      return "failed";
  }
  return "?";
}

bool OptimizeSummary::usable() const {
  return status != OptimizeStatus::kInfeasible && status != OptimizeStatus::kFailed &&
         constraint_violation <= kFeasibilityTolerance;
}

std::string OptimizeSummary::BriefReport() const {
  std::ostringstream s;
  s << "springtune optimize: " << ToString(status) << ", " << harmonics << " harmonics, "
    << iterations << " iterations, " << time_ms << " ms, objective " << objective << " (sinusoid "
    << sinusoid_objective << "), violation " << constraint_violation;
  if (!message.empty()) s << ": " << message;
  return s.str();
}

OptimizeResult OptimizeTrajectory(const RobotModel& arm, const Actuation& act, CostIndex index,
                                  const TrajectoryTask& task, const OptimizeOptions& options) {
  const auto t0 = Clock::now();
  arm.Validate();
  act.Validate(arm.dof());
  const std::string bad = options.Validate();
  if (!bad.empty()) throw std::invalid_argument("optimize options: " + bad);
  if (!(std::isfinite(task.period) && task.period > 0.0)) {
    throw std::invalid_argument("optimize: period must be positive and finite");
  }
  if (!task.joint_limits.empty() && static_cast<int>(task.joint_limits.size()) != arm.dof()) {
    throw std::invalid_argument("optimize: joint_limits must have one entry per joint");
  }
  if (index == CostIndex::kJT && !act.has_motors()) {
    throw std::invalid_argument("optimize: index JT needs motor data on every joint");
  }
  OptimizeResult result;
  OptimizeSummary& sum = result.summary;
  auto finish = [&]() -> OptimizeResult {
    sum.time_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return result;
  };
  for (const std::vector<double>* limits : {&task.torque_limit, &task.speed_limit}) {
    if (!limits->empty() && static_cast<int>(limits->size()) != arm.dof()) {
      throw std::invalid_argument("optimize: torque and speed limits need one entry per joint");
    }
    for (double l : *limits) {
      if (!(l > 0.0)) throw std::invalid_argument("optimize: motor limits must be > 0");
    }
  }
  std::vector<Waypoint> wps;
  const std::string problem = ResolveWaypoints(arm, task, &wps);
  if (!problem.empty()) {
    sum.status = OptimizeStatus::kInfeasible;
    sum.message = problem;
    sum.constraint_violation = kInfinity;
    return finish();
  }
  const auto deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(options.time_limit_s));

  internal::ContinueHarmonics(arm, act, index, task, wps, options, deadline, &result);
  return finish();
}

}  // namespace springtune
