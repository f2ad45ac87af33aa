// The simulated arm as it is built: the robot's links (planar, physics.md §1, or from URDF), one
// actuator per joint (§2) with the spring installed in it, and the DC motor behind each gearbox
// (§3, paper eq. 10–15). Plain data with a Validate() that throws naming the joint and field; the
// physics that moves it is in arm_plant.hpp, the run in sim_arm.hpp.
//
// A joint either has a motor angle of its own (a SEA with a finite spring: the spring
// K (θ − q) sits between motor and link) or the motor drives the link directly (a PEA, whose
// spring K (q_e − q) acts on the link, and the rigid joint, a SEA with K = +∞ or a PEA with
// K = 0): physics.md §2 says both reduce to the same rigid baseline, and so does the plant.
#pragma once

#include <optional>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"

namespace springtune::drivers {

struct SimJoint {
  double motor_inertia = 0.0;       // Jm, reflected to the link side, kg·m²
  SpringSetting spring;             // as installed (nominal: what the reference assumes)
  std::optional<MotorModel> motor;  // without one there is no current, I_RMS or JT
};

struct SimArmModel {
  RobotModel robot;
  ActuatorType type = ActuatorType::kSea;
  std::vector<SimJoint> joints;

  int dof() const { return robot.dof(); }
  // Joint j has a motor angle θ_j of its own: a SEA joint with a finite spring.
  bool series(int joint) const;
  // Throws std::invalid_argument naming the offending joint and field.
  void Validate() const;
};

// The arm of a task's actuation (motor inertias and motors) with the given springs installed:
// the optimal ones of a result, or any others (paper Table IV). Throws std::invalid_argument
// when the counts disagree.
SimArmModel MakeSimArmModel(const RobotModel& robot, const Actuation& actuation,
                            const std::vector<SpringSetting>& springs);

}  // namespace springtune::drivers
