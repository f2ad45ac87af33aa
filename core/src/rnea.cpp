// Non-template parts of rnea.hpp: the mass matrix, the bias forces and forward dynamics.
#include "springtune/core/rnea.hpp"

#include <Eigen/Cholesky>

namespace springtune {
namespace {

void CheckSize(const RobotModel& robot, const Eigen::VectorXd& v, const char* what) {
  if (v.size() != robot.dof()) {
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(robot.dof()) +
                                " values, got " + std::to_string(v.size()));
  }
}

}  // namespace

Eigen::MatrixXd MassMatrix(const RobotModel& robot, const Eigen::VectorXd& q) {
  CheckSize(robot, q, "MassMatrix: q");
  const int n = robot.dof();
  DynamicsData<double> data(robot);
  Eigen::VectorXd zero = Eigen::VectorXd::Zero(n), e = zero, column(n);
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    e.setZero();
    e(i) = 1.0;
    SpatialInverseDynamics(robot, data, q.data(), zero.data(), e.data(), column.data(), false);
    m.col(i) = column;
  }
  return 0.5 * (m + m.transpose());  // symmetric to rounding; make it exactly so
}

Eigen::VectorXd BiasForces(const RobotModel& robot, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& dq) {
  CheckSize(robot, q, "BiasForces: q");
  CheckSize(robot, dq, "BiasForces: dq");
  DynamicsData<double> data(robot);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(robot.dof());
  Eigen::VectorXd tau(robot.dof());
  InverseDynamics(robot, data, q.data(), dq.data(), zero.data(), tau.data());
  return tau;
}

Eigen::VectorXd ForwardDynamics(const RobotModel& robot, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& dq, const Eigen::VectorXd& tau) {
  CheckSize(robot, tau, "ForwardDynamics: tau");
  return MassMatrix(robot, q).ldlt().solve(tau - BiasForces(robot, q, dq));
}

}  // namespace springtune
