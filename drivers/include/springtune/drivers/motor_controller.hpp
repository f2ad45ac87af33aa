// The position controller of each motor: PD on the motor angle around the reference, with the
// reference's motor torque as feed-forward,
//   τ_m = τ_ff(t) + Kp (θ_d(t) − θ) + Kd (θ̇_d(t) − θ̇),
// θ, θ̇ as measured (with the sensor noise, if any). On the arm the reference was planned for,
// the feed-forward alone keeps it on the reference and the PD terms stay zero; the PD only
// answers what the plan did not know (a spring off its value, friction, noise, the start).
//
// Default gains place both poles of the motor's own loop at the bandwidth ω_c:
//   Kp = J ω_c²,   Kd = 2 ζ J ω_c,   ω_c = max(10 Ω, 2 √(K / J)),
// J the inertia the motor moves (Jm behind a series spring; Jm + M_jj(q_d(0)) when it drives the
// link directly), K the spring on it, Ω = 2π/T. 10 Ω leaves the reference's fundamental well
// inside the loop; 2 √(K/J) keeps the spring, which adds K to the loop's stiffness, at a
// quarter of Kp at most, so the poles stay near ω_c.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm_model.hpp"

namespace springtune::drivers {

struct ControllerGains {
  std::vector<double> kp;  // N·m/rad, per joint
  std::vector<double> kd;  // N·m·s/rad, per joint
};

// bandwidth <= 0: the automatic ω_c above. Throws std::invalid_argument when the model and
// the reference disagree in joints.
ControllerGains DefaultGains(const SimArmModel& model, const ArmReference& reference,
                             double bandwidth, double damping_ratio);

// tau = τ_ff + Kp (θ_d − theta) + Kd (θ̇_d − dtheta), per joint.
void MotorTorque(const ControllerGains& gains, const ReferencePoint& reference,
                 const Eigen::VectorXd& theta, const Eigen::VectorXd& dtheta, Eigen::VectorXd* tau);

}  // namespace springtune::drivers
