// The immutable description of what springtune computes on: the planar serial arm of
// physics.md §1, the actuator of each joint (§2), the motor data JT needs (§3, paper eq. 15)
// and the cost index to minimise. Plain data with a Validate() that says what is wrong; the
// algorithms live in free functions elsewhere (Pinocchio's Model/Data split).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace springtune {

inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr double kGravity = 9.81;  // m/s², along −y in a vertical plane (physics.md §1)

enum class Plane { kHorizontal, kVertical };

// Link j rotates about the end of link j−1. Lengths in m, mass in kg, inertia about the link's
// own centre of mass in kg·m², viscous joint damping in N·m·s/rad.
struct Link {
  double length = 0.0;
  double mass = 0.0;
  double com = 0.0;  // distance of the centre of mass from the joint, along the link
  double inertia = 0.0;
  double damping = 0.0;
};

struct ArmModel {
  Plane plane = Plane::kHorizontal;
  std::vector<Link> links;

  int dof() const { return static_cast<int>(links.size()); }
  double gravity() const { return plane == Plane::kVertical ? kGravity : 0.0; }
  // Throws std::invalid_argument naming the offending link and field.
  void Validate() const;
};

enum class ActuatorType { kSea, kPea, kRigid };
enum class CostIndex { kJ1, kJ2, kJT };

const char* ToString(ActuatorType type);
const char* ToString(CostIndex index);

// DC motor behind a gearbox (paper eq. 10–15): γe = R / K_I², recovery η ∈ [0, 1].
struct MotorModel {
  double resistance = 0.0;       // Ω
  double torque_constant = 0.0;  // N·m/A
  double gear_ratio = 1.0;       // N
  double recovery = 0.0;         // η: share of braking power recovered

  double gamma_e() const { return resistance / (torque_constant * torque_constant); }
  // Weight of ∫τ² in JT: γe / N².
  double copper_weight() const { return gamma_e() / (gear_ratio * gear_ratio); }
};

// One joint's actuator: reflected rotor inertia, the admissible spring range and, for a PEA,
// the admissible preload range. k_max and the preload bounds may be infinite.
struct JointActuator {
  double motor_inertia = 0.0;
  double k_min = 0.0;
  double k_max = kInfinity;
  double preload_min = -kInfinity;
  double preload_max = kInfinity;
  std::optional<MotorModel> motor;
  std::vector<double> catalogue;  // stiffness values the lab owns (paper Table II, K*)
};

struct Actuation {
  ActuatorType type = ActuatorType::kSea;
  std::vector<JointActuator> joints;

  bool has_motors() const;
  void Validate(int dof) const;
};

// The spring of one joint. SEA: stiffness may be +∞ (rigid). PEA: stiffness 0 is rigid and the
// preload is then irrelevant. The preload is meaningful for PEA only.
struct SpringSetting {
  double stiffness = kInfinity;
  double preload = 0.0;
};

// J1 [W²·s], J2 [N²·m²·s], JT [J] of physics.md §3. JT is NaN where motors are not given.
struct IndexSet {
  double J1 = 0.0;
  double J2 = 0.0;
  double JT = 0.0;

  double Get(CostIndex index) const;
  IndexSet& operator+=(const IndexSet& other);
};

}  // namespace springtune
