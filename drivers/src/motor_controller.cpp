// The motors' position controller (motor_controller.hpp).
#include "springtune/drivers/motor_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "springtune/core/rnea.hpp"

namespace springtune::drivers {

ControllerGains DefaultGains(const SimArmModel& model, const ArmReference& reference,
                             double bandwidth, double damping_ratio) {
  const int n = model.dof();
  if (reference.dof() != n) {
    throw std::invalid_argument("DefaultGains: arm has " + std::to_string(n) +
                                " joints, reference " + std::to_string(reference.dof()));
  }
  const Eigen::VectorXd q0 = EvaluateAt(reference.q, 0.0).col(0);
  const Eigen::MatrixXd mass = MassMatrix(model.robot, q0);
  const double fundamental = 6.283185307179586476925286766559 / reference.period;
  ControllerGains gains;
  for (int j = 0; j < n; ++j) {
    const SimJoint& joint = model.joints[j];
    const bool series = model.series(j);
    const double J = joint.motor_inertia + (series ? 0.0 : mass(j, j));
    const bool sprung = series || model.type == ActuatorType::kPea;
    const double K = sprung ? joint.spring.stiffness : 0.0;
    const double wc = bandwidth > 0.0
                          ? bandwidth
                          : std::max(10.0 * fundamental, J > 0.0 ? 2.0 * std::sqrt(K / J) : 0.0);
    gains.kp.push_back(J * wc * wc);
    gains.kd.push_back(2.0 * damping_ratio * J * wc);
  }
  return gains;
}

void MotorTorque(const ControllerGains& gains, const ReferencePoint& reference,
                 const Eigen::VectorXd& theta, const Eigen::VectorXd& dtheta,
                 Eigen::VectorXd* tau) {
  const Eigen::Index n = theta.size();
  tau->resize(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    (*tau)(j) = reference.tau(j) + gains.kp[j] * (reference.theta(j) - theta(j)) +
                gains.kd[j] * (reference.dtheta(j) - dtheta(j));
  }
}

}  // namespace springtune::drivers
