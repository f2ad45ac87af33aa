// The co-optimisation of the trajectory and its springs (physics.md §5, paper §V–VI, problem
// (19)): choose a periodic q(t) through the task's waypoints that minimises
//   Σ_j min_{K_j in bounds} J_j(K_j; q),
// with the inner minimum in closed form (J1, J2) or by the global sweep (JT, SEA) inside the
// objective: the optimiser sees only the trajectory's Fourier coefficients. The waypoint
// equalities are linear in the coefficients, so they are eliminated exactly (a particular
// solution plus a null-space basis). On the free directions a dense damped Newton method
// (Gauss–Newton model plus a secant term) stays on the Cartesian equalities (of spatial
// robots, and of planar arms with n > 2) and inside the joint and motor limits on the grid;
// where a limit binds, Ipopt finishes. Gradients are exact: the envelope theorem gives
// d/dq min_K J = ∂J/∂q at K̂, and ∂f, ∂ḟ, ∂f̈ come from forward-mode dual numbers over the
// Taylor-mode dynamics.
//
// Harmonics: the sinusoid, then 3, 7, 15, … (2H + 1, capped at max_harmonics), each count
// started at the last one's optimum, on a search grid of 4 samples per harmonic; the best
// count is polished on the converged grid (16 per harmonic). Automatic counts stop when the
// Gauss–Newton model predicts the next count gains less than min_improvement.
//
// Thread safety: Debian's Ipopt 3.11 with MUMPS is not thread-safe. OptimizeTrajectory must
// never run twice at the same time in one process; run concurrent solves in separate
// processes (the daemon's worker pool does).
#pragma once

#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "springtune/core/dynamics.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune {

struct Waypoint {
  double time = 0.0;
  std::optional<Eigen::VectorXd> q;  // joint space, one value per joint
  // The tip's Cartesian position in the root frame: (x, y, 0) for a planar arm.
  std::optional<Eigen::Vector3d> point;
  Elbow elbow = Elbow::kUp;  // branch of a planar two-link arm's inverse kinematics
  bool rest = false;         // zero joint velocity there
};

struct JointLimit {
  double min = -kInfinity;
  double max = kInfinity;
};

struct TrajectoryTask {
  double period = 0.0;
  std::vector<Waypoint> waypoints;
  std::vector<JointLimit> joint_limits;  // empty, or one per joint
  // |τ_j(t)| <= torque_limit[j] and |ω_j(t)| <= speed_limit[j] on the grid, with the springs
  // at their optimum for each trajectory (exact constraint gradients: the springs' own
  // dependence on the trajectory by the implicit function theorem). Empty, or one per joint
  // (+∞: none).
  std::vector<double> torque_limit;
  std::vector<double> speed_limit;
};

struct IterationInfo {
  int harmonics = 0;
  int iteration = 0;
  double objective = 0.0;
  double infeasibility = 0.0;
  int samples = 0;  // the grid the objective is on (the search's, then the polish's)
};

struct OptimizeOptions {
  // 0: automatic: 1, 3, 7, … while the model predicts the next count improves the
  // objective by at least min_improvement (relative). H > 0: the sinusoid, then H.
  int harmonics = 0;
  int max_harmonics = 10;  // cap of the automatic choice
  double min_improvement = 1e-3;
  int max_iterations = 500;  // Newton or Ipopt iterations per solve
  double tolerance = 1e-8;
  double time_limit_s = 120.0;  // for the whole optimisation
  // Grid of the objective and the limits; 0: a search grid of 4 per harmonic (>= 32; JT 16),
  // then the optimum polished on 16 per harmonic (>= 64).
  int samples = 0;
  // Called after every iteration; returning false stops the solve (status kStopped).
  std::function<bool(const IterationInfo&)> on_iteration;

  std::string Validate() const;  // empty when valid
};

enum class OptimizeStatus {
  kSolved,
  kAcceptable,
  kIterationLimit,
  kTimeLimit,
  kStopped,
  kInfeasible,
  kFailed
};
const char* ToString(OptimizeStatus status);

struct OptimizeSummary {
  OptimizeStatus status = OptimizeStatus::kFailed;
  std::string message;
  int iterations = 0;  // Newton and Ipopt iterations over all harmonic counts
  double time_ms = 0.0;
  double constraint_violation = 0.0;  // of the returned trajectory
  int harmonics = 0;
  double objective = 0.0;           // Σ_j min_K J_j of the returned trajectory
  double sinusoid_objective = 0.0;  // the same for the best sinusoid
  // Entry h − 1: the best objective met with at most h harmonics (the counts the schedule
  // skips carry the last one's; NaN before the first feasible one).
  std::vector<double> objective_by_harmonics;
  // Every iteration over all harmonic counts, in order (at most kMaxHistory: a plot of
  // the solve after the fact; on_iteration gives them live).
  std::vector<IterationInfo> history;
  static constexpr std::size_t kMaxHistory = 10000;

  bool usable() const;  // a trajectory that meets the constraints was found
  std::string BriefReport() const;
};

struct OptimizeResult {
  OptimizeSummary summary;
  FourierTrajectory trajectory;  // the optimum (valid when summary.usable())
  FourierTrajectory sinusoid;    // the best single-harmonic trajectory through the waypoints
  bool has_sinusoid = false;     // false when no sinusoid meets the waypoints
};

// Two waypoints ask for one configuration when their times agree to kSameWaypointTime of the
// period and their joint angles (rad), or their tip positions (m) where one of them is a
// point, to kSameWaypointPosition. 1e-9 lies far above the rounding the values go through (a
// time in a period, the forward kinematics of a metre-scale arm: ~1e-15), so a point written
// from the joint angles by another tool is still the same waypoint, and far below what an arm
// can tell apart (an encoder's step, a robot's repeatability: ~1e-5 rad, ~1e-5 m), so two
// waypoints this close cannot ask for different motions. Closer than that, they are one
// waypoint; farther apart at the same time, no trajectory meets both.
inline constexpr double kSameWaypointTime = 1e-12;     // of the period
inline constexpr double kSameWaypointPosition = 1e-9;  // rad, m

// How two waypoints contradict each other, if they do.
enum class WaypointConflict {
  kNone,            // different times, or one configuration
  kJointAngles,     // both give q, and the q differ
  kPoints,          // both give a point, and the points differ
  kElbow,           // the same point of a planar two-link arm on different elbow branches
  kJointsAndPoint,  // q's tip is not at the other's point
  // A planar two-link arm's q with its tip at the point, on the other elbow branch.
  kJointsOnOtherBranch,
};

// Whether two waypoint times are one (to kSameWaypointTime of the period).
bool SameWaypointTime(double a, double b, double period);

// The contradiction check of the parser (proto) and of ResolveWaypoints, on the waypoints as
// written.
WaypointConflict FindWaypointConflict(const RobotModel& arm, double period, const Waypoint& a,
                                      const Waypoint& b);

// Joint-space waypoints of the task (inverse kinematics for the planar two-link Cartesian
// ones; the others stay Cartesian and become equality constraints).
// Returns an empty string on success, else a message naming the waypoint that cannot be met
// (unreachable point, contradictory waypoints, a waypoint outside the joint limits).
// Waypoints at one time that ask for one configuration (FindWaypointConflict) become one.
std::string ResolveWaypoints(const RobotModel& arm, const TrajectoryTask& task,
                             std::vector<Waypoint>* joint_waypoints);

// Throws std::invalid_argument for inputs that disagree (sizes, invalid model); infeasible
// tasks come back as summary.status == kInfeasible with a message.
OptimizeResult OptimizeTrajectory(const RobotModel& arm, const Actuation& actuation,
                                  CostIndex index, const TrajectoryTask& task,
                                  const OptimizeOptions& options = {});

}  // namespace springtune
