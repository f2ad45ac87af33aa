// The load along a trajectory and the motor's torque, speed and angle (actuation.hpp).
#include "springtune/core/actuation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "springtune/core/lanes.hpp"
#include "springtune/core/rnea.hpp"
#include "springtune/core/taylor.hpp"

namespace springtune {

LoadProfile ComputeLoad(const RobotModel& model, const Kinematics& kin) {
  const int n = model.dof();
  if (kin.dof() != n) {
    throw std::invalid_argument("ComputeLoad: expected kinematics of " + std::to_string(n) +
                                " joints, got " + std::to_string(kin.dof()));
  }
  const int M = kin.samples();
  LoadProfile load;
  load.f.resize(n, M);
  load.df.resize(n, M);
  load.ddf.resize(n, M);
  // Second-order Taylor series in s around each grid time: q(t+s) = q + q̇ s + q̈ s²/2, and so
  // on one order up for q̇ and q̈; the result's coefficients are f, ḟ, f̈/2. Four samples at a
  // time (lanes.hpp); the last block repeats its last sample where the grid runs out.
  using T2 = Taylor<2, Lanes>;
  constexpr int W = Lanes::kWidth;
  DynamicsData<T2> data(model);
  std::vector<T2> q(n), dq(n), ddq(n), f(n);
  for (int m0 = 0; m0 < M; m0 += W) {
    for (int j = 0; j < n; ++j) {
      for (int l = 0; l < W; ++l) {
        const int m = std::min(m0 + l, M - 1);
        q[j].c[0].Set(l, kin.d[0](j, m));
        q[j].c[1].Set(l, kin.d[1](j, m));
        q[j].c[2].Set(l, 0.5 * kin.d[2](j, m));
        dq[j].c[0].Set(l, kin.d[1](j, m));
        dq[j].c[1].Set(l, kin.d[2](j, m));
        dq[j].c[2].Set(l, 0.5 * kin.d[3](j, m));
        ddq[j].c[0].Set(l, kin.d[2](j, m));
        ddq[j].c[1].Set(l, kin.d[3](j, m));
        ddq[j].c[2].Set(l, 0.5 * kin.d[4](j, m));
      }
    }
    InverseDynamics(model, data, q.data(), dq.data(), ddq.data(), f.data());
    for (int l = 0; l < W && m0 + l < M; ++l) {
      for (int j = 0; j < n; ++j) {
        load.f(j, m0 + l) = f[j].c[0][l];
        load.df(j, m0 + l) = f[j].c[1][l];
        load.ddf(j, m0 + l) = 2.0 * f[j].c[2][l];
      }
    }
  }
  return load;
}

JointSignals ExtractJoint(const Kinematics& kin, const LoadProfile& load, int joint,
                          double motor_inertia) {
  JointSignals s;
  s.period = kin.period;
  s.weight = kin.period / kin.samples();
  s.motor_inertia = motor_inertia;
  s.q = kin.d[0].row(joint).transpose();
  s.dq = kin.d[1].row(joint).transpose();
  s.ddq = kin.d[2].row(joint).transpose();
  s.f = load.f.row(joint).transpose();
  s.df = load.df.row(joint).transpose();
  s.ddf = load.ddf.row(joint).transpose();
  s.a = motor_inertia * s.ddq + s.f;
  s.b = motor_inertia * s.ddf;
  return s;
}

std::vector<JointSignals> ComputeJointSignals(const RobotModel& model, const Actuation& actuation,
                                              const FourierTrajectory& trajectory, int samples) {
  if (trajectory.dof() != model.dof() || static_cast<int>(actuation.joints.size()) != model.dof()) {
    throw std::invalid_argument("ComputeJointSignals: arm has " + std::to_string(model.dof()) +
                                " links, trajectory " + std::to_string(trajectory.dof()) +
                                " joints, actuation " + std::to_string(actuation.joints.size()));
  }
  if (samples < 1) throw std::invalid_argument("ComputeJointSignals: samples must be >= 1");
  const Kinematics kin = SampleKinematics(trajectory, samples);
  const LoadProfile load = ComputeLoad(model, kin);
  std::vector<JointSignals> out;
  out.reserve(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    out.push_back(ExtractJoint(kin, load, j, actuation.joints[j].motor_inertia));
  }
  return out;
}

void MotorMotion(const JointSignals& s, ActuatorType type, const SpringSetting& spring,
                 Eigen::VectorXd* tau, Eigen::VectorXd* omega, Eigen::VectorXd* theta) {
  const bool sea_spring = type == ActuatorType::kSea && std::isfinite(spring.stiffness);
  const bool pea_spring = type == ActuatorType::kPea && spring.stiffness != 0.0;
  if (sea_spring) {
    const double u = 1.0 / spring.stiffness;
    if (tau) *tau = s.a + u * s.b;
    if (omega) *omega = s.dq + u * s.df;
    if (theta) *theta = s.q + u * s.f;
    return;
  }
  if (pea_spring) {
    if (tau) *tau = s.a + spring.stiffness * (s.q.array() - spring.preload).matrix();
  } else if (tau) {
    *tau = s.a;
  }
  if (omega) *omega = s.dq;
  if (theta) *theta = s.q;
}

}  // namespace springtune
