// What the simulated arm is told to do: the motor reference over one period. The result
// document's `trajectory` block (and the dispatch message) carries uniform samples of θ_d
// (motor angle), q_d (the link motion it was planned for) and τ_ff (the motor torque along it,
// physics.md §2) per joint; trigonometric interpolation (FourierFromSamples) turns them into
// smooth periodic functions whose derivatives are exact, so the controller's θ̇_d is not a
// finite difference. The task's waypoints ride along as Cartesian points at their times, to
// measure the end effector's distance from them (paper Tables IV and VI).
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune::drivers {

// The end effector should be at `point` (m) at `time` (s, in [0, T)) of every period.
struct CartesianWaypoint {
  double time = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the tip in the root frame (z = 0: planar)
};

struct ArmReference {
  double period = 0.0;
  FourierTrajectory q;  // q_d: monitoring (tracking error) and the initial link state
  FourierTrajectory
      theta;              // θ_d: what the motor position loop follows (= q_d without a SEA spring)
  FourierTrajectory tau;  // τ_ff: the motor torque the reference needs, the feed-forward
  std::vector<CartesianWaypoint> waypoints;

  int dof() const { return q.dof(); }
  // Throws std::invalid_argument when the three series disagree in period or joints, or a
  // waypoint is outside [0, T) or not finite.
  void Validate() const;
};

// Samples are joints × N over [0, T), t_k = k T / N (N >= 3), as in the result document.
// Harmonics at the rounding floor (below 1e-13 of the largest coefficient) are dropped: they
// cost time in every evaluation and add nothing.
ArmReference ReferenceFromSamples(double period, const Eigen::MatrixXd& q,
                                  const Eigen::MatrixXd& theta, const Eigen::MatrixXd& tau);

// The reference of a sampled solution (SampleSolution: the optimal springs' or any others').
ArmReference ReferenceFromSolution(const TrajectorySamples& samples);

// The motor reference that makes the links follow `trajectory` with `springs` installed:
// θ = q + f/K, τ = a + b/K for a SEA, θ = q for a PEA or rigid joint (physics.md §2). This is
// how a lab re-plans the motor for a spring other than the optimal one (paper Table IV).
ArmReference PlanReference(const RobotModel& robot, const Actuation& actuation,
                           const FourierTrajectory& trajectory,
                           const std::vector<SpringSetting>& springs, int samples = 256);

// A joint-space waypoint as the Cartesian point of its tip (TipPosition).
CartesianWaypoint WaypointFromJoints(const RobotModel& robot, double time,
                                     const Eigen::VectorXd& q);

// The reference at one time, with the velocities the controller needs.
struct ReferencePoint {
  Eigen::VectorXd q, dq, theta, dtheta, tau;
  std::vector<double> cos_kt, sin_kt;  // workspace: cos kΩt, sin kΩt
};

// Evaluates all three series at t with one sin/cos pair and the angle-addition recurrence
// (the series of a 256-sample reference have up to 127 harmonics; the simulation evaluates
// them four times a step). point's vectors are sized on first use and reused after.
void EvaluateReference(const ArmReference& reference, double t, ReferencePoint* point);

}  // namespace springtune::drivers
