// The co-optimisation of the trajectory and its springs (physics.md §5, paper §V–VI, problem
// (19)): choose a periodic q(t) through the task's waypoints that minimises
//   Σ_j min_{K_j in bounds} J_j(K_j; q),
// with the inner minimum in closed form (J1, J2) or by the global sweep (JT, SEA) inside the
// objective: the optimiser sees only the trajectory's Fourier coefficients. The waypoint
// equalities are linear in the coefficients, so they are eliminated exactly (a particular
// solution plus a null-space basis); Ipopt then works on the free directions, with joint
// limits and motor torque/speed limits on the grid and the Cartesian equalities (of spatial
// robots, and of planar arms with n > 2) as constraints. Gradients
// are exact: the envelope theorem gives d/dq min_K J = ∂J/∂q at K̂, and ∂f, ∂ḟ, ∂f̈ come from
// forward-mode dual numbers over the Taylor-mode dynamics.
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
};

struct OptimizeOptions {
  // 0: automatic: raise the count until two raises in a row improve the objective by less
  // than min_improvement (relative).
  int harmonics = 0;
  int max_harmonics = 10;  // cap of the automatic choice
  double min_improvement = 1e-3;
  int max_iterations = 500;  // Ipopt iterations per harmonic count
  double tolerance = 1e-8;
  double time_limit_s = 120.0;  // for the whole optimisation
  int samples = 0;              // grid of the objective and the limits; 0: 16 per harmonic, >= 64
  // Called after every Ipopt iteration; returning false stops the solve (status kStopped).
  std::function<bool(const IterationInfo&)> on_iteration;
  // Run Ipopt's first-order derivative checker on every solve (tests; slow, prints nothing).
  bool check_derivatives = false;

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
  int iterations = 0;  // Ipopt iterations over all harmonic counts
  double time_ms = 0.0;
  double constraint_violation = 0.0;  // of the returned trajectory
  int harmonics = 0;
  double objective = 0.0;                      // Σ_j min_K J_j of the returned trajectory
  double sinusoid_objective = 0.0;             // the same for the best sinusoid
  std::vector<double> objective_by_harmonics;  // entry h−1: the optimum with h harmonics
  int derivative_errors = -1;  // with check_derivatives: entries Ipopt's checker flagged
  // Every Ipopt iteration over all harmonic counts, in order (at most kMaxHistory: a plot of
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

// Joint-space waypoints of the task (inverse kinematics for the planar two-link Cartesian
// ones; the others stay Cartesian and become equality constraints).
// Returns an empty string on success, else a message naming the waypoint that cannot be met
// (unreachable point, contradictory waypoints, a waypoint outside the joint limits).
std::string ResolveWaypoints(const RobotModel& arm, const TrajectoryTask& task,
                             std::vector<Waypoint>* joint_waypoints);

// Throws std::invalid_argument for inputs that disagree (sizes, invalid model); infeasible
// tasks come back as summary.status == kInfeasible with a message.
OptimizeResult OptimizeTrajectory(const RobotModel& arm, const Actuation& actuation,
                                  CostIndex index, const TrajectoryTask& task,
                                  const OptimizeOptions& options = {});

}  // namespace springtune
