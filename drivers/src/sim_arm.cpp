// The simulated arm's run: N periods of the closed loop (closed_loop.hpp) on the step grid,
// and the steady-state figures (sim_arm.hpp).
#include "springtune/drivers/sim_arm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "closed_loop.hpp"
#include "springtune/core/kinematics.hpp"
#include "springtune/drivers/arm_plant.hpp"
#include "springtune/drivers/motor_controller.hpp"

namespace springtune::drivers {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ℓ(x, η) of physics.md §3: braking power is recovered at the share η.
double Loss(double power, double recovery) { return power >= 0.0 ? power : recovery * power; }

// Integrals of one joint over one or more periods.
struct JointIntegrals {
  double j1 = 0.0, j2 = 0.0, jt = 0.0, current2 = 0.0, error2 = 0.0, error_max = 0.0;

  void Add(const JointIntegrals& o) {
    j1 += o.j1;
    j2 += o.j2;
    jt += o.jt;
    current2 += o.current2;
    error2 += o.error2;
    error_max = std::max(error_max, o.error_max);
  }
};

// A waypoint's place on the step grid of a period.
struct WaypointEvent {
  int step = 0;
  double offset = 0.0;  // s after the grid point
  int index = 0;
};

}  // namespace

SimArmSummary SimulateArm(const SimArmModel& model, const ArmReference& reference,
                          const SimArmOptions& options, const TelemetryCallback& telemetry) {
  const auto start = std::chrono::steady_clock::now();
  model.Validate();
  reference.Validate();
  const int n = model.dof();
  if (reference.dof() != n) {
    throw std::invalid_argument("SimulateArm: arm has " + std::to_string(n) +
                                " joints, reference " + std::to_string(reference.dof()));
  }
  SimArmSummary summary;
  summary.message = options.ValidateFor(n);
  if (!summary.message.empty()) return summary;
  summary.status = SimStatus::kCompleted;

  const ArmPlant plant = MakeArmPlant(model, options.stiffness_error, options.coulomb_friction,
                                      options.friction_velocity);
  ControllerGains gains = DefaultGains(model, reference, options.bandwidth, options.damping_ratio);
  if (!options.kp.empty()) gains.kp = options.kp;
  if (!options.kd.empty()) gains.kd = options.kd;
  ClosedLoop loop(plant, reference, gains);

  const double T = reference.period;
  const int N = options.steps_per_cycle > 0 ? options.steps_per_cycle
                                            : AutomaticSteps(plant, reference, loop, options);
  const double dt = T / N;
  summary.steps_per_cycle = N;
  summary.step = dt;

  std::vector<WaypointEvent> waypoint_events;
  for (std::size_t i = 0; i < reference.waypoints.size(); ++i) {
    const double tw = reference.waypoints[i].time;
    const int step = std::min(N - 1, static_cast<int>(std::floor(tw / dt)));
    waypoint_events.push_back({step, tw - step * dt, static_cast<int>(i)});
  }
  std::sort(waypoint_events.begin(), waypoint_events.end(),
            [](const WaypointEvent& a, const WaypointEvent& b) { return a.step < b.step; });
  const std::size_t W = reference.waypoints.size();
  std::vector<double> distance_sum(W, 0.0), distance_max(W, 0.0), cycle_distance(W, 0.0);

  std::mt19937_64 rng(options.noise_seed);
  Eigen::VectorXd x = ReferenceState(plant, reference, 0.0);
  Eigen::VectorXd k1(plant.state_size()), next(plant.state_size()), event(plant.state_size()),
      scratch(plant.state_size());
  std::vector<JointIntegrals> total(n), cycle(n);
  double last_j1 = kNaN, last_j2 = kNaN;
  const bool streaming = telemetry && options.telemetry_rate > 0.0;
  long long telemetry_index = 0;
  TelemetrySample sample;
  sample.theta.resize(n);
  Eigen::VectorXd dtheta_measured(n);

  for (int c = 0; c < options.cycles && summary.status == SimStatus::kCompleted; ++c) {
    const bool measuring = c >= options.warmup_cycles;
    for (JointIntegrals& ji : cycle) ji = JointIntegrals{};
    std::fill(cycle_distance.begin(), cycle_distance.end(), 0.0);
    std::size_t next_waypoint = 0;
    for (int k = 0; k < N; ++k) {
      const double t = T * (static_cast<double>(c) + static_cast<double>(k) / N);
      loop.DrawNoise(options.position_noise_std, options.velocity_noise_std, rng);
      if (!loop.Derivative(t, x, &k1)) {
        summary.status = SimStatus::kDiverged;
        break;
      }
      if (measuring) {
        for (int j = 0; j < n; ++j) {
          const SimJoint& joint = model.joints[j];
          // The torque the lab computes from the measured current, τ = N K_I i.
          double tau = loop.torque()(j);
          double current = kNaN;
          if (joint.motor) {
            current = tau / (joint.motor->gear_ratio * joint.motor->torque_constant);
            tau = joint.motor->gear_ratio * joint.motor->torque_constant * current;
          }
          const double power = tau * MotorSpeed(plant, x, j);
          const double error = x(j) - loop.reference().q(j);
          JointIntegrals& ji = cycle[j];
          ji.j1 += dt * power * power;
          ji.j2 += dt * tau * tau;
          if (joint.motor) {
            ji.jt += dt * (joint.motor->copper_weight() * tau * tau +
                           Loss(power, joint.motor->recovery));
            ji.current2 += dt * current * current;
          }
          ji.error2 += dt * error * error;
          ji.error_max = std::max(ji.error_max, std::fabs(error));
        }
        for (; next_waypoint < waypoint_events.size() && waypoint_events[next_waypoint].step == k;
             ++next_waypoint) {
          const WaypointEvent& w = waypoint_events[next_waypoint];
          if (!loop.Step(t, x, k1, w.offset, &event)) continue;
          const Eigen::Vector3d p = TipPosition(plant.robot, event.head(plant.dof()));
          cycle_distance[w.index] = (p - reference.waypoints[w.index].point).norm();
        }
      }
      while (streaming) {
        const double te = static_cast<double>(telemetry_index) / options.telemetry_rate;
        if (te >= t + dt) break;
        const double h = std::max(0.0, te - t);
        if (!loop.Step(t, x, k1, h, &event) || !loop.Derivative(t + h, event, &scratch)) break;
        sample.t = te;
        sample.cycle = c;
        loop.Measure(event, &sample.theta, &dtheta_measured, &sample.q);
        sample.torque = loop.torque();
        sample.current.resize(n);
        for (int j = 0; j < n; ++j) {
          const SimJoint& joint = model.joints[j];
          sample.current(j) =
              joint.motor
                  ? sample.torque(j) / (joint.motor->gear_ratio * joint.motor->torque_constant)
                  : kNaN;
        }
        ++telemetry_index;
        if (!telemetry(sample)) {
          summary.status = SimStatus::kStopped;
          summary.message =
              "the telemetry callback stopped the run at t = " + std::to_string(te) + " s";
          break;
        }
      }
      if (summary.status != SimStatus::kCompleted) break;
      if (!loop.Step(t, x, k1, dt, &next)) {
        summary.status = SimStatus::kDiverged;
        break;
      }
      x.swap(next);
    }
    if (summary.status == SimStatus::kDiverged) {
      summary.message = "the state stopped being finite in cycle " + std::to_string(c) +
                        ": the step is too large for the dynamics (steps_per_cycle, kp, kd) " +
                        "or a directly driven joint has no inertia";
    }
    if (summary.status != SimStatus::kCompleted) continue;
    ++summary.cycles;
    if (!measuring) continue;
    // A period is counted only once it is complete.
    double j1 = 0.0, j2 = 0.0;
    for (int j = 0; j < n; ++j) {
      total[j].Add(cycle[j]);
      j1 += cycle[j].j1;
      j2 += cycle[j].j2;
    }
    if (summary.measured_cycles > 0) {
      summary.cycle_change = std::max(std::fabs(j1 - last_j1) / std::max(std::fabs(j1), 1e-300),
                                      std::fabs(j2 - last_j2) / std::max(std::fabs(j2), 1e-300));
    }
    for (std::size_t i = 0; i < W; ++i) {
      distance_sum[i] += cycle_distance[i];
      distance_max[i] = std::max(distance_max[i], cycle_distance[i]);
    }
    last_j1 = j1;
    last_j2 = j2;
    ++summary.measured_cycles;
  }

  const int measured = summary.measured_cycles;
  const double scale = measured > 0 ? 1.0 / measured : kNaN;
  summary.indices = IndexSet{0.0, 0.0, 0.0};
  summary.current_rms_total = 0.0;
  for (int j = 0; j < n; ++j) {
    const JointIntegrals& ji = total[j];
    JointReport r;
    const bool motor = model.joints[j].motor.has_value();
    r.indices = IndexSet{ji.j1 * scale, ji.j2 * scale, motor ? ji.jt * scale : kNaN};
    r.current_rms = motor ? std::sqrt(ji.current2 * scale / T) : kNaN;
    r.tracking_rms = std::sqrt(ji.error2 * scale / T);
    r.tracking_max = measured > 0 ? ji.error_max : kNaN;
    r.stiffness = plant.motor_slot[j] >= 0 || model.type == ActuatorType::kPea
                      ? plant.stiffness[j]
                      : model.joints[j].spring.stiffness;
    r.kp = gains.kp[j];
    r.kd = gains.kd[j];
    summary.indices += r.indices;
    summary.current_rms_total += r.current_rms;
    summary.joints.push_back(r);
  }
  for (std::size_t i = 0; i < W; ++i) {
    WaypointReport w;
    w.time = reference.waypoints[i].time;
    w.point = reference.waypoints[i].point;
    w.distance = distance_sum[i] * scale;
    w.max_distance = measured > 0 ? distance_max[i] : kNaN;
    summary.waypoints.push_back(w);
  }
  summary.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return summary;
}

}  // namespace springtune::drivers
