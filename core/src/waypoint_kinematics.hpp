// The robot's tip at a Cartesian waypoint's time as a function of the trajectory's Fourier
// coefficients x (cooptimization_objective.hpp's layout: joint-major, P = 2H + 1 per joint),
// with its exact Jacobian and weighted Hessian: what the co-optimisation's Cartesian equality
// constraints p(q(t_i; x)) = point ask of Ipopt. At the time whose basis row is b0
// (CoOptimizationObjective::Basis(t_i, 0)), q_j = b0 · x_j is linear in x, so the chain rule
// through kinematics.hpp's derivatives in q is
//   ∂p/∂x_j = ∂p/∂q_j b0,   Σ_c w_c ∂²p_c/∂x_a∂x_b = (Σ_c w_c ∂²p_c/∂q_a∂q_b) b0ᵀ b0.
// Written out here rather than as dense products with a ∂q/∂x of n × nP, which is mostly zeros.
#pragma once

#include <Eigen/Core>

#include "springtune/core/robot_model.hpp"

namespace springtune::internal {

// q_j = b0 · x_j: the joint angles at the time whose basis row is b0. x has robot-many blocks
// of b0.size() coefficients (the caller's sizes; checked by the kinematics below).
Eigen::VectorXd JointsAtBasis(const Eigen::VectorXd& x, const Eigen::RowVectorXd& b0);

// ∂p/∂x of the tip's first `dims` coordinates (2: a planar robot's point, 3: a spatial one) at
// the joint angles q = JointsAtBasis(x, b0): dims × n·b0.size().
Eigen::MatrixXd TipJacobianInCoefficients(const RobotModel& robot, const Eigen::VectorXd& q,
                                          const Eigen::RowVectorXd& b0, int dims);

// Adds Σ_c w_c ∂²p_c/∂x∂x (n·b0.size() square, symmetric) to *h, which has that size: the
// Cartesian equalities' share of the Lagrangian Hessian, with w their multipliers (zero past
// `dims`). Added in place so that the Lagrangian is summed in one order.
void AddTipHessianInCoefficients(const RobotModel& robot, const Eigen::VectorXd& q,
                                 const Eigen::RowVectorXd& b0, const Eigen::Vector3d& weights,
                                 Eigen::MatrixXd* h);

}  // namespace springtune::internal
