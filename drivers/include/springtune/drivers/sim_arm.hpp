// The simulated elastic arm (issue 5, "The simulated arm"): runs a motor reference on the
// plant of arm_plant.hpp under the controller of motor_controller.hpp, N periods with a
// fixed-step RK4, and measures at steady state what the lab measures on the real arm (paper
// §VII, Tables IV and VI), per period, averaged over the cycles after the warm-up:
//   J1 = Σ_j ∫ (τ_j ω_j)²,  J2 = Σ_j ∫ τ_j²,  JT = Σ_j [γe/N² ∫ τ_j² + ∫ ℓ(τ_j ω_j, η_j)]
// (physics.md §3) with τ_j = N K_I i_j the motor torque from the simulated current and ω_j the
// simulated motor speed; I_RMS,j = √(1/T ∫ i_j²) (paper eq. 24); the tracking error q − q_d;
// and the end effector's distance from each waypoint at its time.
//
// The integrals are sums over the step grid (the periodic trapezoidal rule, spectrally
// accurate for a periodic steady state; second order where ℓ has its kink), so the
// figures converge with the integrator: the automatic step bounds ρ·dt, ρ the fastest rate
// of the closed loop linearised along the reference, which keeps the measured indices
// within 0.1 % of those with half the step. Waypoints and telemetry fall between grid points
// and are evaluated there by a partial RK4 step from the grid point before: exact times, same
// order.
//
// Sensor noise is drawn once per step and held over it (a zero-order hold at the step rate):
// the controller sees it, the figures do not (they are the arm's true motion and current, not
// a second measurement of them). Telemetry streams what a driver would read from the sensors.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm_model.hpp"

namespace springtune::drivers {

struct SimArmOptions {
  // The run.
  int cycles = 3;           // periods simulated in all, warm-up included
  int warmup_cycles = 1;    // periods skipped before measuring (the start's transient)
  int steps_per_cycle = 0;  // RK4 steps per period; 0: automatic
  // Automatic step: ρ·dt at most this, ρ the fastest rate of the closed loop linearised
  // along the reference (or of the reference itself). 0.2 keeps the indices within 5e-5 of
  // those at half the step on the examples: the 0.1 % requirement with a wide margin.
  double step_accuracy = 0.2;
  int min_steps_per_cycle = 256;

  // The real world's imperfections.
  double stiffness_error = 0.0;     // the installed springs are (1 + e) × the nominal ones
  double position_noise_std = 0.0;  // rad, Gaussian, on the measured q and θ
  double velocity_noise_std = 0.0;  // rad/s, Gaussian, on the measured q̇ and θ̇
  std::uint64_t noise_seed = 1;
  std::vector<double> coulomb_friction;  // N·m per joint, at the link joints; empty: none
  double friction_velocity = 0.05;       // rad/s: width of the tanh that smooths sign(q̇)

  // The motor position controller (motor_controller.hpp).
  double bandwidth = 0.0;  // rad/s; 0: automatic
  double damping_ratio = 1.0;
  std::vector<double> kp, kd;  // per joint, overriding the bandwidth's; empty: automatic

  double telemetry_rate = 0.0;  // Hz; 0: no telemetry

  // Empty when valid, else what is wrong, naming the field. ValidateFor also checks the sizes
  // of the per-joint fields against the arm's joints.
  std::string Validate() const;
  std::string ValidateFor(int dof) const;
};

// One telemetry sample: what the sensors read (noise included) and the motor current.
struct TelemetrySample {
  double t = 0.0;            // s since the start
  int cycle = 0;             // period index, 0-based
  Eigen::VectorXd q, theta;  // rad (θ = q where the motor drives the link directly)
  Eigen::VectorXd current;   // A (NaN for a joint without a motor model)
  Eigen::VectorXd torque;    // N·m, motor torque on the link side
};

// Returning false stops the run (status kStopped).
using TelemetryCallback = std::function<bool(const TelemetrySample&)>;

enum class SimStatus { kCompleted, kStopped, kDiverged, kInvalidOptions };
const char* ToString(SimStatus status);

struct JointReport {
  IndexSet indices;           // per period; JT NaN without a motor model
  double current_rms = 0.0;   // A (NaN without a motor model)
  double tracking_rms = 0.0;  // rad, of q − q_d
  double tracking_max = 0.0;  // rad, max |q − q_d|
  double stiffness = 0.0;     // N·m/rad as installed (with the stiffness error)
  double kp = 0.0, kd = 0.0;  // the controller's gains
};

struct WaypointReport {
  double time = 0.0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // the goal (z = 0 for a planar arm)
  double distance = 0.0;                            // m, mean over the measured cycles
  double max_distance = 0.0;                        // m
};

struct SimArmSummary {
  SimStatus status = SimStatus::kInvalidOptions;
  std::string message;
  int cycles = 0;           // periods simulated to their end
  int measured_cycles = 0;  // periods the figures average over
  int steps_per_cycle = 0;
  double step = 0.0;  // s
  double time_ms = 0.0;

  IndexSet indices;  // per period, whole arm
  std::vector<JointReport> joints;
  double current_rms_total = 0.0;  // A, Σ_j I_RMS,j (paper Tables IV, VI: I_RMS,Total)
  std::vector<WaypointReport> waypoints;
  // Largest relative change of J1 or J2 between the last two measured periods: how steady the
  // steady state is (0 with one measured period).
  double cycle_change = 0.0;

  bool ok() const { return status == SimStatus::kCompleted; }
  std::string BriefReport() const;
};

// Runs the reference on the arm. Starts on the reference (q = q_d(0), θ = θ_d(0), velocities
// from it). Throws std::invalid_argument when the model is invalid or the model and the
// reference disagree (sizes); invalid options come back as kInvalidOptions with the message.
SimArmSummary SimulateArm(const SimArmModel& model, const ArmReference& reference,
                          const SimArmOptions& options = {},
                          const TelemetryCallback& telemetry = {});

}  // namespace springtune::drivers
