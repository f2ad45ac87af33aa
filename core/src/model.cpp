// Validation and small helpers of the model types (model.hpp).
#include "springtune/core/model.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace springtune {
namespace {

void Require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

bool NonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

void ArmModel::Validate() const {
  Require(!links.empty(), "arm: expected at least one link, got none");
  for (std::size_t j = 0; j < links.size(); ++j) {
    const Link& l = links[j];
    const std::string at = "link " + std::to_string(j + 1) + ": ";
    Require(std::isfinite(l.length) && l.length > 0.0,
            at + "length must be positive and finite, got " + std::to_string(l.length));
    Require(NonNegative(l.mass), at + "mass must be >= 0, got " + std::to_string(l.mass));
    Require(std::isfinite(l.com), at + "com must be finite");
    Require(NonNegative(l.inertia), at + "inertia must be >= 0, got " + std::to_string(l.inertia));
    Require(NonNegative(l.damping), at + "damping must be >= 0, got " + std::to_string(l.damping));
  }
}

const char* ToString(ActuatorType type) {
  switch (type) {
    case ActuatorType::kSea:
      return "sea";
    case ActuatorType::kPea:
      return "pea";
    case ActuatorType::kRigid:
      return "rigid";
  }
  return "?";
}

const char* ToString(CostIndex index) {
  switch (index) {
    case CostIndex::kJ1:
      return "J1";
    case CostIndex::kJ2:
      return "J2";
    case CostIndex::kJT:
      return "JT";
  }
  return "?";
}

bool Actuation::has_motors() const {
  for (const JointActuator& j : joints) {
    if (!j.motor) return false;
  }
  return !joints.empty();
}

void Actuation::Validate(int dof) const {
  Require(static_cast<int>(joints.size()) == dof, "actuation: expected " + std::to_string(dof) +
                                                      " joints (one per link), got " +
                                                      std::to_string(joints.size()));
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const JointActuator& a = joints[j];
    const std::string at = "joint " + std::to_string(j + 1) + ": ";  // for people: from 1
    Require(NonNegative(a.motor_inertia), at + "motor_inertia must be >= 0");
    Require(std::isfinite(a.k_min), at + "stiffness min must be finite");
    if (type == ActuatorType::kSea) {
      Require(a.k_min > 0.0, at + "SEA stiffness min must be > 0 (K -> 0 disconnects the link)");
    } else {
      Require(a.k_min >= 0.0, at + "stiffness min must be >= 0");
    }
    Require(!std::isnan(a.k_max) && a.k_max >= a.k_min, at + "stiffness max must be >= min");
    Require(
        !std::isnan(a.preload_min) && !std::isnan(a.preload_max) && a.preload_min <= a.preload_max,
        at + "preload min must be <= max");
    if (a.motor) {
      const MotorModel& m = *a.motor;
      Require(NonNegative(m.resistance), at + "motor resistance must be >= 0");
      Require(std::isfinite(m.torque_constant) && m.torque_constant > 0.0,
              at + "motor torque_constant must be > 0");
      Require(std::isfinite(m.gear_ratio) && m.gear_ratio > 0.0,
              at + "motor gear_ratio must be > 0");
      Require(m.recovery >= 0.0 && m.recovery <= 1.0, at + "motor recovery must be in [0, 1]");
    }
    for (double k : a.catalogue) {
      Require(std::isfinite(k) && (type == ActuatorType::kSea ? k > 0.0 : k >= 0.0),
              at + "catalogue stiffness values must be finite and positive");
    }
  }
}

double IndexSet::Get(CostIndex index) const {
  switch (index) {
    case CostIndex::kJ1:
      return J1;
    case CostIndex::kJ2:
      return J2;
    case CostIndex::kJT:
      return JT;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

IndexSet& IndexSet::operator+=(const IndexSet& other) {
  J1 += other.J1;
  J2 += other.J2;
  JT += other.JT;
  return *this;
}

}  // namespace springtune
