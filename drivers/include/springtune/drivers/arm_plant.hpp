// The physics the simulated arm integrates: the robot's links (planar or from URDF) driven through
// the actuators of §2, as a first-order system ẋ = F(x, τ_m) for the motor torques τ_m.
//
// State x = [q; q̇; θ_s; θ̇_s], θ_s the motor angles of the series joints only (a SEA joint with a
// finite spring). With the core's inverse dynamics f(q, q̇, q̈) = M(q) q̈ + C q̇ + D q̇ + g:
//   links   (M(q) + diag(Jm_direct)) q̈ = τ_link − f(q, q̇, 0) − τ_c tanh(q̇ / v_c)
//   series  τ_link = K (θ − q),              Jm θ̈ = τ_m − K (θ − q)
//   PEA     τ_link = τ_m + K (q_e − q)       (the motor drives the link, Jm adds to M_jj)
//   rigid   τ_link = τ_m                     (the PEA with K = 0; the SEA with K = +∞)
// M(q) comes from the same Newton–Euler kernel by unit accelerations (as core MassMatrix does,
// here without allocating), so that the closed loop reproduces exactly the dynamics the
// optimiser planned with. Coulomb friction τ_c sign(q̇) is smoothed by a tanh of width v_c:
// the discontinuity would cut a fixed-step RK4 to first order at every velocity reversal.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/rnea.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/drivers/sim_arm_model.hpp"

namespace springtune::drivers {

struct ArmPlant {
  RobotModel robot;
  std::vector<int> motor_slot;        // per joint: its index among θ_s, or −1 for direct drive
  std::vector<double> stiffness;      // K_j as really installed (series or PEA spring; 0: none)
  std::vector<double> preload;        // q_e,j (PEA)
  std::vector<double> motor_inertia;  // Jm_j
  std::vector<double> coulomb;        // τ_c,j, N·m (0: none)
  double friction_velocity = 0.05;    // v_c, rad/s
  int motors = 0;                     // series joints: the size of θ_s

  int dof() const { return robot.dof(); }
  int state_size() const { return 2 * (dof() + motors); }
};

// The plant of a validated model whose real springs are (1 + stiffness_error) times the
// nominal ones; coulomb is empty (none) or one torque per joint. Throws std::invalid_argument
// for an invalid model or sizes that disagree.
ArmPlant MakeArmPlant(const SimArmModel& model, double stiffness_error,
                      const std::vector<double>& coulomb, double friction_velocity);

// Preallocated workspace of PlantDerivative (Pinocchio's Data).
struct PlantData {
  explicit PlantData(const ArmPlant& plant);
  DynamicsData<double> dynamics;
  Eigen::VectorXd zero, unit, column, bias, link_torque, ddq;
  Eigen::MatrixXd mass;
  Eigen::LLT<Eigen::MatrixXd> llt;
};

// dx = F(x, tau_m) (tau_m: one link-side motor torque per joint). Returns false when the mass
// matrix is not positive definite at x (a link without inertia driven directly, or a state
// that has blown up); dx is then left unspecified.
bool PlantDerivative(const ArmPlant& plant, PlantData& data, const Eigen::VectorXd& x,
                     const Eigen::VectorXd& tau_m, Eigen::VectorXd* dx);

// The motor angle and speed of joint j (link side): θ_j, θ̇_j for a series joint, else q_j, q̇_j.
double MotorAngle(const ArmPlant& plant, const Eigen::VectorXd& x, int joint);
double MotorSpeed(const ArmPlant& plant, const Eigen::VectorXd& x, int joint);

// The state in which the arm starts: the reference's q, q̇ and, for series joints, θ, θ̇.
Eigen::VectorXd PlantState(const ArmPlant& plant, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& dq, const Eigen::VectorXd& theta,
                           const Eigen::VectorXd& dtheta);

}  // namespace springtune::drivers
