// The simulated arm's description and its checks (sim_arm_model.hpp).
#include "springtune/drivers/sim_arm_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace springtune::drivers {
namespace {

std::string JointField(int joint, const char* field) {
  return "sim arm: joints[" + std::to_string(joint) + "]." + field;
}

void CheckMotor(int joint, const MotorModel& m) {
  if (!(std::isfinite(m.resistance) && m.resistance >= 0.0)) {
    throw std::invalid_argument(JointField(joint, "motor.resistance") +
                                ": expected a resistance >= 0 Ω, got " +
                                std::to_string(m.resistance));
  }
  if (!(std::isfinite(m.torque_constant) && m.torque_constant > 0.0)) {
    throw std::invalid_argument(JointField(joint, "motor.torque_constant") +
                                ": expected K_I > 0 N·m/A, got " +
                                std::to_string(m.torque_constant));
  }
  if (!(std::isfinite(m.gear_ratio) && m.gear_ratio > 0.0)) {
    throw std::invalid_argument(JointField(joint, "motor.gear_ratio") + ": expected N > 0, got " +
                                std::to_string(m.gear_ratio));
  }
  if (!(m.recovery >= 0.0 && m.recovery <= 1.0)) {
    throw std::invalid_argument(JointField(joint, "motor.recovery") +
                                ": expected η in [0, 1], got " + std::to_string(m.recovery));
  }
}

}  // namespace

bool SimArmModel::series(int joint) const {
  return type == ActuatorType::kSea && std::isfinite(joints.at(joint).spring.stiffness);
}

void SimArmModel::Validate() const {
  robot.Validate();
  if (static_cast<int>(joints.size()) != dof()) {
    throw std::invalid_argument("sim arm: expected one joint per link (" + std::to_string(dof()) +
                                "), got " + std::to_string(joints.size()));
  }
  for (int j = 0; j < dof(); ++j) {
    const SimJoint& joint = joints[j];
    if (!(std::isfinite(joint.motor_inertia) && joint.motor_inertia >= 0.0)) {
      throw std::invalid_argument(JointField(j, "motor_inertia") +
                                  ": expected Jm >= 0 kg·m², got " +
                                  std::to_string(joint.motor_inertia));
    }
    const double K = joint.spring.stiffness;
    if (type == ActuatorType::kSea) {
      if (!(K > 0.0)) {
        throw std::invalid_argument(JointField(j, "spring.stiffness") +
                                    ": a SEA spring must be > 0 N·m/rad (+inf: rigid), got " +
                                    std::to_string(K));
      }
      // A massless rotor behind a spring has no dynamics of its own: θ would be algebraic.
      if (std::isfinite(K) && !(joint.motor_inertia > 0.0)) {
        throw std::invalid_argument(JointField(j, "motor_inertia") +
                                    ": a SEA joint with a finite spring needs Jm > 0");
      }
    } else if (type == ActuatorType::kPea) {
      if (!(std::isfinite(K) && K >= 0.0)) {
        throw std::invalid_argument(JointField(j, "spring.stiffness") +
                                    ": a PEA spring must be finite and >= 0 N·m/rad, got " +
                                    std::to_string(K));
      }
      if (!std::isfinite(joint.spring.preload)) {
        throw std::invalid_argument(JointField(j, "spring.preload") + ": must be finite");
      }
    }
    if (joint.motor) CheckMotor(j, *joint.motor);
  }
}

SimArmModel MakeSimArmModel(const RobotModel& robot, const Actuation& actuation,
                            const std::vector<SpringSetting>& springs) {
  const std::size_t n = static_cast<std::size_t>(robot.dof());
  if (actuation.joints.size() != n || springs.size() != n) {
    throw std::invalid_argument("MakeSimArmModel: the robot has " + std::to_string(n) +
                                " joints, actuation " + std::to_string(actuation.joints.size()) +
                                " joints, springs " + std::to_string(springs.size()));
  }
  SimArmModel model;
  model.robot = robot;
  model.type = actuation.type;
  model.joints.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    model.joints[j].motor_inertia = actuation.joints[j].motor_inertia;
    model.joints[j].motor = actuation.joints[j].motor;
    model.joints[j].spring = springs[j];
    // kRigid keeps no spring: normalise to the form the plant reads.
    if (actuation.type == ActuatorType::kRigid) model.joints[j].spring.stiffness = 0.0;
  }
  return model;
}

}  // namespace springtune::drivers
