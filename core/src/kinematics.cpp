// Forward kinematics of the tip and its exact derivatives (kinematics.hpp).
#include "springtune/core/kinematics.hpp"

#include <Eigen/Geometry>
#include <stdexcept>
#include <string>

namespace springtune {

ChainPoses ForwardPoses(const RobotModel& robot, const Eigen::VectorXd& q) {
  const int n = robot.dof();
  if (q.size() != n) {
    throw std::invalid_argument("ForwardPoses: expected " + std::to_string(n) +
                                " joint values, got " + std::to_string(q.size()));
  }
  ChainPoses poses;
  poses.rotation.resize(n);
  poses.origin.resize(n);
  poses.axis.resize(n);
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int j = 0; j < n; ++j) {
    const RobotBody& b = robot.bodies[j];
    p += R * b.translation;
    R = R * b.rotation;
    poses.origin[j] = p;
    poses.axis[j] = R * b.axis;
    R = R * Eigen::AngleAxisd(q(j), b.axis).toRotationMatrix();
    poses.rotation[j] = R;
  }
  poses.tip = p + R * robot.tip_translation;
  poses.tip_rotation = R * robot.tip_rotation;
  return poses;
}

Eigen::Vector3d TipPosition(const RobotModel& robot, const Eigen::VectorXd& q) {
  return ForwardPoses(robot, q).tip;
}

Eigen::MatrixXd TipJacobian(const RobotModel& robot, const Eigen::VectorXd& q) {
  const ChainPoses poses = ForwardPoses(robot, q);
  Eigen::MatrixXd J(3, robot.dof());
  for (int i = 0; i < robot.dof(); ++i) J.col(i) = poses.axis[i].cross(poses.tip - poses.origin[i]);
  return J;
}

Eigen::MatrixXd TipHessian(const RobotModel& robot, const Eigen::VectorXd& q,
                           const Eigen::Vector3d& weights) {
  const ChainPoses poses = ForwardPoses(robot, q);
  const int n = robot.dof();
  Eigen::MatrixXd J(3, n);
  for (int i = 0; i < n; ++i) J.col(i) = poses.axis[i].cross(poses.tip - poses.origin[i]);
  Eigen::MatrixXd H(n, n);
  for (int i = 0; i < n; ++i) {
    for (int k = i; k < n; ++k) {
      H(i, k) = H(k, i) = weights.dot(poses.axis[i].cross(Eigen::Vector3d(J.col(k))));
    }
  }
  return H;
}

}  // namespace springtune
