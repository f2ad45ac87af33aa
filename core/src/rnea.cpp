// Non-template parts of rnea.hpp: the mass matrix, the bias forces and forward dynamics.
#include "springtune/core/rnea.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

namespace springtune {
namespace {

void CheckSize(const RobotModel& robot, const Eigen::VectorXd& v, const char* what) {
  if (v.size() != robot.dof()) {
    throw std::invalid_argument(std::string(what) + ": expected " + std::to_string(robot.dof()) +
                                " values, got " + std::to_string(v.size()));
  }
}

}  // namespace

std::vector<AlignedBody> AlignBodies(const RobotModel& robot) {
  std::vector<AlignedBody> out(robot.bodies.size());
  Eigen::Matrix3d parent = Eigen::Matrix3d::Identity();  // A_{j-1}; the root is not turned
  for (std::size_t j = 0; j < robot.bodies.size(); ++j) {
    const RobotBody& b = robot.bodies[j];
    const Eigen::Matrix3d A =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), b.axis).toRotationMatrix();
    AlignedBody& a = out[j];
    a.rotation = parent.transpose() * b.rotation * A;
    a.translation = parent.transpose() * b.translation;
    a.com = A.transpose() * b.com;
    a.inertia = A.transpose() * b.inertia * A;
    a.mass = b.mass;
    a.damping = b.damping;
    // Exactly the identity (a planar arm, most URDF joints): skip its products.
    a.identity = (a.rotation - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() == 0.0;
    parent = A;
  }
  return out;
}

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
