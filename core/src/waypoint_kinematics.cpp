// The tip at a waypoint in the Fourier coefficients, by the chain rule (waypoint_kinematics.hpp).
#include "waypoint_kinematics.hpp"

#include <stdexcept>
#include <string>

#include "springtune/core/kinematics.hpp"

namespace springtune::internal {

Eigen::VectorXd JointsAtBasis(const Eigen::VectorXd& x, const Eigen::RowVectorXd& b0) {
  const Eigen::Index P = b0.size();
  if (P == 0 || x.size() % P != 0) {
    throw std::invalid_argument("JointsAtBasis: expected a multiple of the basis row's " +
                                std::to_string(P) + " coefficients, got " +
                                std::to_string(x.size()));
  }
  const Eigen::Index n = x.size() / P;
  Eigen::VectorXd q(n);
  for (Eigen::Index j = 0; j < n; ++j) q(j) = b0.dot(x.segment(j * P, P));
  return q;
}

Eigen::MatrixXd TipJacobianInCoefficients(const RobotModel& robot, const Eigen::VectorXd& q,
                                          const Eigen::RowVectorXd& b0, int dims) {
  if (dims < 1 || dims > 3) {
    throw std::invalid_argument(
        "TipJacobianInCoefficients: expected 1 to 3 point coordinates, got " +
        std::to_string(dims));
  }
  const Eigen::Index P = b0.size();
  const int n = robot.dof();
  const Eigen::MatrixXd J = TipJacobian(robot, q);
  Eigen::MatrixXd dpdx = Eigen::MatrixXd::Zero(dims, n * P);
  for (int j = 0; j < n; ++j) {
    for (int c = 0; c < dims; ++c) dpdx.block(c, j * P, 1, P) = J(c, j) * b0;
  }
  return dpdx;
}

void AddTipHessianInCoefficients(const RobotModel& robot, const Eigen::VectorXd& q,
                                 const Eigen::RowVectorXd& b0, const Eigen::Vector3d& weights,
                                 Eigen::MatrixXd* h) {
  const Eigen::Index P = b0.size();
  const int n = robot.dof();
  if (h->rows() != n * P || h->cols() != n * P) {
    throw std::invalid_argument("AddTipHessianInCoefficients: expected a " + std::to_string(n * P) +
                                " × " + std::to_string(n * P) + " Hessian, got " +
                                std::to_string(h->rows()) + " × " + std::to_string(h->cols()));
  }
  const Eigen::MatrixXd outer = b0.transpose() * b0;
  const Eigen::MatrixXd Hq = TipHessian(robot, q, weights);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) h->block(a * P, b * P, P, P) += Hq(a, b) * outer;
  }
}

}  // namespace springtune::internal
