// Forward kinematics of the robot's tip frame with its exact derivatives, for the Cartesian
// waypoints of an optimisation (equality constraints with exact Jacobian and Hessian) and for
// the simulated arm's waypoint distances. For a chain of revolute joints with world axes a_i
// through points o_i and the tip at p:
//   ∂p/∂q_i = a_i × (p − o_i),   ∂²p/∂q_i∂q_k = a_min(i,k) × ∂p/∂q_max(i,k)
// (rotating joint k moves every axis, point and the tip beyond it about a_k; the Jacobi
// identity turns the product rule into the single cross product).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "springtune/core/robot_model.hpp"

namespace springtune {

// The pose of every body frame and of the tip in the root frame at q.
struct ChainPoses {
  std::vector<Eigen::Matrix3d> rotation;  // body j's axes in the root frame
  std::vector<Eigen::Vector3d> origin;    // joint j's origin in the root frame
  std::vector<Eigen::Vector3d> axis;      // joint j's axis in the root frame (unit)
  Eigen::Matrix3d tip_rotation;
  Eigen::Vector3d tip;
};

// q has robot.dof() entries (throws std::invalid_argument otherwise).
ChainPoses ForwardPoses(const RobotModel& robot, const Eigen::VectorXd& q);

// The tip frame's origin in the root frame.
Eigen::Vector3d TipPosition(const RobotModel& robot, const Eigen::VectorXd& q);

// ∂p/∂q: 3 × n.
Eigen::MatrixXd TipJacobian(const RobotModel& robot, const Eigen::VectorXd& q);

// Σ_c w_c ∂²p_c/∂q∂q: n × n, symmetric (the Lagrangian Hessian of weighted tip equalities).
Eigen::MatrixXd TipHessian(const RobotModel& robot, const Eigen::VectorXd& q,
                           const Eigen::Vector3d& weights);

}  // namespace springtune
