// The simulated arm's options checks and its one-line report (sim_arm.hpp).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {
namespace {

// Caps that keep one run bounded: a reference of a 1 s period at a million steps is already
// minutes of simulated work, and a telemetry rate above the step rate only repeats itself.
constexpr int kMaxCycles = 100000;
constexpr int kMaxStepsPerCycle = 10000000;
constexpr double kMaxTelemetryRate = 100000.0;  // Hz

std::string Number(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

bool NonNegative(double x) { return std::isfinite(x) && x >= 0.0; }

std::string CheckPerJoint(const char* field, const std::vector<double>& values) {
  for (std::size_t j = 0; j < values.size(); ++j) {
    if (!NonNegative(values[j])) {
      return std::string(field) + "[" + std::to_string(j) +
             "]: expected a finite value >= 0, got " + Number(values[j]);
    }
  }
  return "";
}

std::string CheckSize(const char* field, const std::vector<double>& values, int dof) {
  if (values.empty() || static_cast<int>(values.size()) == dof) return "";
  return std::string(field) + ": expected one value per joint (" + std::to_string(dof) +
         ") or none, got " + std::to_string(values.size());
}

}  // namespace

std::string SimArmOptions::Validate() const {
  if (cycles < 1 || cycles > kMaxCycles) {
    return "cycles: expected 1.." + std::to_string(kMaxCycles) + ", got " + std::to_string(cycles);
  }
  if (warmup_cycles < 0 || warmup_cycles >= cycles) {
    return "warmup_cycles: expected 0 <= warmup_cycles < cycles (" + std::to_string(cycles) +
           "), got " + std::to_string(warmup_cycles);
  }
  if (steps_per_cycle < 0 || steps_per_cycle > kMaxStepsPerCycle ||
      (steps_per_cycle > 0 && steps_per_cycle < 16)) {
    return "steps_per_cycle: expected 0 (automatic) or 16.." + std::to_string(kMaxStepsPerCycle) +
           ", got " + std::to_string(steps_per_cycle);
  }
  if (!(step_accuracy > 0.0 && step_accuracy <= 1.0)) {
    return "step_accuracy: expected 0 < step_accuracy <= 1, got " + Number(step_accuracy);
  }
  if (min_steps_per_cycle < 16 || min_steps_per_cycle > kMaxStepsPerCycle) {
    return "min_steps_per_cycle: expected 16.." + std::to_string(kMaxStepsPerCycle) + ", got " +
           std::to_string(min_steps_per_cycle);
  }
  if (!(std::isfinite(stiffness_error) && stiffness_error > -1.0)) {
    return "stiffness_error: expected a finite fraction > -1 (installed K = (1 + e) K), got " +
           Number(stiffness_error);
  }
  if (!NonNegative(position_noise_std)) {
    return "position_noise_std: expected a finite value >= 0 rad, got " +
           Number(position_noise_std);
  }
  if (!NonNegative(velocity_noise_std)) {
    return "velocity_noise_std: expected a finite value >= 0 rad/s, got " +
           Number(velocity_noise_std);
  }
  if (std::string e = CheckPerJoint("coulomb_friction", coulomb_friction); !e.empty()) return e;
  if (!(std::isfinite(friction_velocity) && friction_velocity > 0.0)) {
    return "friction_velocity: expected a finite value > 0 rad/s, got " + Number(friction_velocity);
  }
  if (!NonNegative(bandwidth)) {
    return "bandwidth: expected a finite value >= 0 rad/s (0: automatic), got " + Number(bandwidth);
  }
  if (!(std::isfinite(damping_ratio) && damping_ratio > 0.0)) {
    return "damping_ratio: expected a finite value > 0, got " + Number(damping_ratio);
  }
  if (std::string e = CheckPerJoint("kp", kp); !e.empty()) return e;
  if (std::string e = CheckPerJoint("kd", kd); !e.empty()) return e;
  if (!(NonNegative(telemetry_rate) && telemetry_rate <= kMaxTelemetryRate)) {
    return "telemetry_rate: expected 0 (none) .. " + Number(kMaxTelemetryRate) + " Hz, got " +
           Number(telemetry_rate);
  }
  return "";
}

std::string SimArmOptions::ValidateFor(int dof) const {
  if (std::string e = Validate(); !e.empty()) return e;
  if (std::string e = CheckSize("coulomb_friction", coulomb_friction, dof); !e.empty()) return e;
  if (std::string e = CheckSize("kp", kp, dof); !e.empty()) return e;
  if (std::string e = CheckSize("kd", kd, dof); !e.empty()) return e;
  return "";
}

const char* ToString(SimStatus status) {
  switch (status) {
    case SimStatus::kCompleted:
      return "completed";
    case SimStatus::kStopped:
      return "stopped";
    case SimStatus::kDiverged:
      return "diverged";
    case SimStatus::kInvalidOptions:
      return "invalid_options";
  }
  return "unknown";
}

std::string SimArmSummary::BriefReport() const {
  std::string out = ToString(status);
  if (status == SimStatus::kInvalidOptions) return out + ": " + message;
  out += ": " + std::to_string(cycles) + " cycles (" + std::to_string(measured_cycles) +
         " measured) at " + std::to_string(steps_per_cycle) + " steps/cycle";
  if (measured_cycles > 0) {
    double tracking = 0.0;
    for (const JointReport& j : joints) tracking = std::fmax(tracking, j.tracking_rms);
    out += ", J1 " + Number(indices.J1) + " W²·s, J2 " + Number(indices.J2) + " N²·m²·s, JT " +
           Number(indices.JT) + " J, I_RMS " + Number(current_rms_total) + " A, tracking rms " +
           Number(tracking) + " rad";
  }
  out += ", " + Number(time_ms) + " ms";
  if (!message.empty()) out += " (" + message + ")";
  return out;
}

}  // namespace springtune::drivers
