// What the motor must do along a given link trajectory (physics.md §2). The load f and its
// exact time derivatives ḟ, f̈ come from the inverse dynamics run on Taylor series; per joint
// they reduce to a handful of signals on the sample grid from which τ and ω follow for any
// spring in closed form:
//   SEA  τ = a + b/K,  a = Jm q̈ + f,  b = Jm f̈,   ω = q̇ + ḟ/K,   θ = q + f/K
//   PEA  τ = a + K (q − q_e),                       ω = q̇,        θ = q
//   rigid τ = a,                                    ω = q̇
#pragma once

#include <Eigen/Core>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune {

// f, ḟ, f̈ on the sample grid, joints × M.
struct LoadProfile {
  Eigen::MatrixXd f, df, ddf;
};

LoadProfile ComputeLoad(const RobotModel& model, const Kinematics& kinematics);

// One joint's signals on the uniform grid of one period; weight = T / M is the weight of the
// periodic trapezoidal rule, which is spectrally accurate for smooth periodic integrands.
struct JointSignals {
  double period = 0.0;
  double weight = 0.0;
  double motor_inertia = 0.0;
  Eigen::VectorXd q, dq, ddq, f, df, ddf;
  Eigen::VectorXd a, b;  // a = Jm q̈ + f,  b = Jm f̈

  int samples() const { return static_cast<int>(q.size()); }
};

JointSignals ExtractJoint(const Kinematics& kinematics, const LoadProfile& load, int joint,
                          double motor_inertia);

// Signals of every joint of the arm along the trajectory sampled at M points.
std::vector<JointSignals> ComputeJointSignals(const RobotModel& model, const Actuation& actuation,
                                              const FourierTrajectory& trajectory, int samples);

// τ, ω and θ of one joint for a spring setting.
void MotorMotion(const JointSignals& s, ActuatorType type, const SpringSetting& spring,
                 Eigen::VectorXd* tau, Eigen::VectorXd* omega, Eigen::VectorXd* theta = nullptr);

}  // namespace springtune
