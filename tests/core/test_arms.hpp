// Arms, actuators and trajectories shared by the core tests: the paper's two-link arm with the
// masses the examples assume (10 cm, 0.2 kg links), and a few helpers.
#pragma once

#include <random>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune::testing {

inline ArmModel PaperArm(Plane plane = Plane::kHorizontal) {
  ArmModel arm;
  arm.plane = plane;
  arm.links = {Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}, Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}};
  return arm;
}

inline ArmModel ThreeLinkArm(Plane plane = Plane::kVertical) {
  ArmModel arm;
  arm.plane = plane;
  arm.links = {Link{0.30, 1.5, 0.12, 0.012, 0.05}, Link{0.25, 0.9, 0.10, 0.006, 0.03},
               Link{0.15, 0.4, 0.08, 0.001, 0.02}};
  return arm;
}

// The planar arm as a robot that the spatial Newton–Euler kernel computes (its planar fast
// path switched off): the two kernels must agree.
inline RobotModel SpatialOnly(const ArmModel& arm) {
  RobotModel robot(arm);
  robot.planar.reset();
  return robot;
}

inline MotorModel PaperMotor(double recovery = 0.0) {
  return MotorModel{3.69, 0.0184, 186.0, recovery};
}

inline Actuation SeaActuation(int n, double k_min, double k_max, double jm = 0.01) {
  Actuation act;
  act.type = ActuatorType::kSea;
  for (int j = 0; j < n; ++j) {
    JointActuator a;
    a.motor_inertia = jm;
    a.k_min = k_min;
    a.k_max = k_max;
    a.motor = PaperMotor();
    act.joints.push_back(a);
  }
  return act;
}

inline Actuation PeaActuation(int n, double k_min, double k_max, double qe_min, double qe_max) {
  Actuation act = SeaActuation(n, k_min, k_max);
  act.type = ActuatorType::kPea;
  for (JointActuator& a : act.joints) {
    a.preload_min = qe_min;
    a.preload_max = qe_max;
  }
  return act;
}

// The paper's Table II trajectory: q1 = 0.45 cos 4.5t + 1.5, q2 = 1.5 cos 4.5t + 0.1.
inline FourierTrajectory TableIITrajectory() {
  FourierTrajectory t;
  t.period = 2.0 * 3.14159265358979323846 / 4.5;
  t.offset = Eigen::Vector2d(1.5, 0.1);
  t.cos_coeff = Eigen::MatrixXd(2, 1);
  t.cos_coeff << 0.45, 1.5;
  t.sin_coeff = Eigen::MatrixXd::Zero(2, 1);
  return t;
}

// A random multi-harmonic trajectory with decaying coefficients.
inline FourierTrajectory RandomTrajectory(int n, int harmonics, double period, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FourierTrajectory t;
  t.period = period;
  t.offset = Eigen::VectorXd(n);
  t.cos_coeff = Eigen::MatrixXd(n, harmonics);
  t.sin_coeff = Eigen::MatrixXd(n, harmonics);
  for (int j = 0; j < n; ++j) {
    t.offset(j) = u(rng);
    for (int k = 0; k < harmonics; ++k) {
      t.cos_coeff(j, k) = 0.6 * u(rng) / (1 + k * k);
      t.sin_coeff(j, k) = 0.6 * u(rng) / (1 + k * k);
    }
  }
  return t;
}

}  // namespace springtune::testing
