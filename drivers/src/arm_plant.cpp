// The simulated arm's equations of motion (arm_plant.hpp).
#include "springtune/drivers/arm_plant.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace springtune::drivers {

ArmPlant MakeArmPlant(const SimArmModel& model, double stiffness_error,
                      const std::vector<double>& coulomb, double friction_velocity) {
  model.Validate();
  const int n = model.dof();
  if (!coulomb.empty() && static_cast<int>(coulomb.size()) != n) {
    throw std::invalid_argument("MakeArmPlant: expected one Coulomb torque per joint (" +
                                std::to_string(n) + "), got " + std::to_string(coulomb.size()));
  }
  if (!(stiffness_error > -1.0) || !std::isfinite(stiffness_error)) {
    throw std::invalid_argument("MakeArmPlant: stiffness_error must be finite and > -1, got " +
                                std::to_string(stiffness_error));
  }
  ArmPlant plant;
  plant.robot = model.robot;
  plant.friction_velocity = friction_velocity;
  plant.coulomb = coulomb.empty() ? std::vector<double>(n, 0.0) : coulomb;
  for (int j = 0; j < n; ++j) {
    const SimJoint& joint = model.joints[j];
    const bool series = model.series(j);
    const bool pea = model.type == ActuatorType::kPea;
    plant.motor_slot.push_back(series ? plant.motors++ : -1);
    plant.stiffness.push_back(series || pea ? (1.0 + stiffness_error) * joint.spring.stiffness
                                            : 0.0);
    plant.preload.push_back(pea ? joint.spring.preload : 0.0);
    plant.motor_inertia.push_back(joint.motor_inertia);
  }
  return plant;
}

PlantData::PlantData(const ArmPlant& plant)
    : dynamics(plant.robot),
      zero(Eigen::VectorXd::Zero(plant.dof())),
      unit(Eigen::VectorXd::Zero(plant.dof())),
      column(plant.dof()),
      bias(plant.dof()),
      link_torque(plant.dof()),
      ddq(plant.dof()),
      mass(plant.dof(), plant.dof()),
      llt(plant.dof()) {}

bool PlantDerivative(const ArmPlant& plant, PlantData& data, const Eigen::VectorXd& x,
                     const Eigen::VectorXd& tau_m, Eigen::VectorXd* dx) {
  const int n = plant.dof();
  const int m = plant.motors;
  const double* q = x.data();
  const double* dq = x.data() + n;
  dx->resize(plant.state_size());
  // f(q, q̇, 0): Coriolis, damping and gravity, and M(q) column by column.
  InverseDynamics(plant.robot, data.dynamics, q, dq, data.zero.data(), data.bias.data());
  for (int i = 0; i < n; ++i) {
    data.unit.setZero();
    data.unit(i) = 1.0;
    SpatialInverseDynamics(plant.robot, data.dynamics, q, data.zero.data(), data.unit.data(),
                           data.column.data(), false);
    data.mass.col(i) = data.column;
  }
  for (int j = 0; j < n; ++j) {
    const int slot = plant.motor_slot[j];
    double torque = 0.0;
    if (slot >= 0) {
      torque = plant.stiffness[j] * (x(2 * n + slot) - q[j]);
    } else {
      torque = tau_m(j) - plant.stiffness[j] * (q[j] - plant.preload[j]);
      data.mass(j, j) += plant.motor_inertia[j];
    }
    if (plant.coulomb[j] != 0.0) {
      torque -= plant.coulomb[j] * std::tanh(dq[j] / plant.friction_velocity);
    }
    data.link_torque(j) = torque - data.bias(j);
  }
  data.llt.compute(data.mass);
  if (data.llt.info() != Eigen::Success) return false;
  data.ddq = data.llt.solve(data.link_torque);
  dx->segment(0, n) = x.segment(n, n);
  dx->segment(n, n) = data.ddq;
  for (int j = 0; j < n; ++j) {
    const int slot = plant.motor_slot[j];
    if (slot < 0) continue;
    const double spring = plant.stiffness[j] * (x(2 * n + slot) - q[j]);
    (*dx)(2 * n + slot) = x(2 * n + m + slot);
    (*dx)(2 * n + m + slot) = (tau_m(j) - spring) / plant.motor_inertia[j];
  }
  return dx->allFinite();
}

double MotorAngle(const ArmPlant& plant, const Eigen::VectorXd& x, int joint) {
  const int slot = plant.motor_slot[joint];
  return slot >= 0 ? x(2 * plant.dof() + slot) : x(joint);
}

double MotorSpeed(const ArmPlant& plant, const Eigen::VectorXd& x, int joint) {
  const int slot = plant.motor_slot[joint];
  return slot >= 0 ? x(2 * plant.dof() + plant.motors + slot) : x(plant.dof() + joint);
}

Eigen::VectorXd PlantState(const ArmPlant& plant, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& dq, const Eigen::VectorXd& theta,
                           const Eigen::VectorXd& dtheta) {
  const int n = plant.dof();
  Eigen::VectorXd x(plant.state_size());
  x.segment(0, n) = q;
  x.segment(n, n) = dq;
  for (int j = 0; j < n; ++j) {
    const int slot = plant.motor_slot[j];
    if (slot < 0) continue;
    x(2 * n + slot) = theta(j);
    x(2 * n + plant.motors + slot) = dtheta(j);
  }
  return x;
}

}  // namespace springtune::drivers
