// The simulated arm's closed loop (private to drivers/src): the plant of arm_plant.hpp under the
// controller of motor_controller.hpp on a reference, with the sensor noise held over a step;
// its RK4 step; and the automatic step size. SimulateArm (sim_arm.cpp) runs it and measures.
#pragma once

#include <Eigen/Core>
#include <random>

#include "springtune/drivers/arm_plant.hpp"
#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/motor_controller.hpp"
#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {

class ClosedLoop {
 public:
  ClosedLoop(const ArmPlant& plant, const ArmReference& reference, const ControllerGains& gains);

  // ẋ at (t, x); afterwards torque() is the motor torque applied and reference() the
  // reference at t. False when the state is not finite or the mass matrix is singular.
  bool Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd* dx);

  // One RK4 step of size h from (t, x), with k1 = ẋ(t, x) already known. The noise is held.
  bool Step(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& k1, double h,
            Eigen::VectorXd* out);

  // What the sensors read at x: q and θ (θ = q for direct drive), with the held noise.
  void Measure(const Eigen::VectorXd& x, Eigen::VectorXd* theta, Eigen::VectorXd* dtheta,
               Eigen::VectorXd* q = nullptr) const;

  // New noise for the next step (none where the standard deviation is 0).
  void DrawNoise(double position_std, double velocity_std, std::mt19937_64& rng);

  // (M(q)^{-1})_jj at the last Derivative's state: how fast a torque moves joint j.
  double InverseMassDiagonal(int joint) const;

  const Eigen::VectorXd& torque() const { return tau_; }
  const ReferencePoint& reference() const { return point_; }

 private:
  const ArmPlant& plant_;
  const ArmReference& reference_;
  const ControllerGains& gains_;
  PlantData data_;
  ReferencePoint point_;
  Eigen::VectorXd noise_q_, noise_dq_, noise_theta_, noise_dtheta_;
  Eigen::VectorXd theta_, dtheta_, tau_;
  Eigen::VectorXd k2_, k3_, k4_, stage_;
};

// The arm on the reference at time t.
Eigen::VectorXd ReferenceState(const ArmPlant& plant, const ArmReference& reference, double t);

// RK4 steps per period for options.step_accuracy (sim_arm.hpp), at least
// options.min_steps_per_cycle.
int AutomaticSteps(const ArmPlant& plant, const ArmReference& reference, ClosedLoop& loop,
                   const SimArmOptions& options);

}  // namespace springtune::drivers
