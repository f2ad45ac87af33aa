// The stiffness-only problem of a given trajectory (stiffness_solver.hpp).
#include "springtune/core/stiffness_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "springtune/core/indices.hpp"
#include "springtune/core/optimal_spring.hpp"

namespace springtune {
namespace {

SpringSetting RigidSetting(ActuatorType type) {
  SpringSetting s;
  s.stiffness = type == ActuatorType::kPea ? 0.0 : kInfinity;
  return s;
}

// The spring at stiffness K: for a PEA with its best preload for the index.
SpringSetting AtStiffness(const JointSignals& s, ActuatorType type, const JointActuator& a,
                          CostIndex index, double K) {
  if (type == ActuatorType::kPea) return BestPreload(s, a, index, K).spring;
  SpringSetting setting;
  setting.stiffness = K;
  return setting;
}

ComparisonEntry Evaluate(const std::string& label, const std::vector<JointSignals>& signals,
                         const Actuation& act, std::vector<SpringSetting> springs) {
  ComparisonEntry e;
  e.label = label;
  e.springs = std::move(springs);
  for (std::size_t j = 0; j < signals.size(); ++j) {
    e.per_joint.push_back(JointIndices(signals[j], act.type, act.joints[j], e.springs[j]));
    e.total += e.per_joint.back();
  }
  return e;
}

ComparisonEntry Unavailable(const std::string& label, std::size_t joints) {
  // A PEA with unbounded K_max: the spring would lock the joint at its preload.
  ComparisonEntry e;
  e.label = label;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  e.springs.assign(joints, SpringSetting{kInfinity, nan});
  e.per_joint.assign(joints, IndexSet{nan, nan, nan});
  e.total = IndexSet{nan, nan, nan};
  return e;
}

StiffnessSweep Sweep(const JointSignals& s, ActuatorType type, const JointActuator& a,
                     CostIndex index, const SpringSetting& optimum, int points) {
  StiffnessSweep sweep;
  if (points <= 0) return sweep;
  double upper = a.k_max;
  if (!std::isfinite(upper)) {
    const double anchor = std::isfinite(optimum.stiffness) && optimum.stiffness > 0.0
                              ? optimum.stiffness
                              : std::max(a.k_min, 1e-3);
    upper = std::max({10.0 * anchor, 100.0 * a.k_min, 1e-3});
  }
  double lower = a.k_min > 0.0 ? a.k_min : upper * 1e-4;
  if (std::isfinite(optimum.stiffness) && optimum.stiffness > 0.0) {
    lower = std::min(lower, optimum.stiffness);
  }
  for (int i = 0; i < points; ++i) {
    const double x = points == 1 ? 0.0 : static_cast<double>(i) / (points - 1);
    const double K = (upper > lower) ? lower * std::pow(upper / lower, x) : lower;
    const SpringSetting spring = AtStiffness(s, type, a, index, K);
    sweep.stiffness.push_back(K);
    if (type == ActuatorType::kPea) sweep.preload.push_back(spring.preload);
    sweep.values.push_back(JointIndices(s, type, a, spring));
  }
  return sweep;
}

double RelativeChange(const StiffnessSolution& a, const StiffnessSolution& b, CostIndex index) {
  double worst = 0.0;
  for (std::size_t e = 0; e < a.comparison.size(); ++e) {
    const IndexSet& x = a.comparison[e].total;
    const IndexSet& y = b.comparison[e].total;
    const IndexSet& rigid = b.comparison[1].total;
    for (CostIndex i : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
      const double u = x.Get(i);
      const double v = y.Get(i);
      if (!std::isfinite(u) || !std::isfinite(v)) continue;
      // Indices near zero (a resonant spring) are judged against the rigid arm's scale.
      const double scale = std::max(std::fabs(v), 1e-12 * std::fabs(rigid.Get(i)));
      if (scale > 0.0) worst = std::max(worst, std::fabs(u - v) / scale);
    }
  }
  (void)index;
  return worst;
}

}  // namespace

std::string StiffnessOptions::Validate() const {
  if (integration_samples != 0 && (integration_samples < 16 || integration_samples > (1 << 20))) {
    return "integration_samples must be 0 (automatic) or in [16, 1048576]";
  }
  if (min_integration_samples < 16 || min_integration_samples > max_integration_samples) {
    return "min_integration_samples must be >= 16 and <= max_integration_samples";
  }
  if (max_integration_samples > (1 << 20)) return "max_integration_samples must be <= 1048576";
  if (!(convergence_tolerance >= 1e-14 && convergence_tolerance <= 1e-3)) {
    return "convergence_tolerance must be in [1e-14, 1e-3]";
  }
  if (!(time_limit_s >= 0.0 && time_limit_s <= 86400.0)) {
    return "time_limit_s must be 0 (none) or in (0, 86400]";
  }
  if (sweep_points < 0 || sweep_points > 10000) return "sweep_points must be in [0, 10000]";
  return "";
}

StiffnessSolution SolveStiffnessAt(const RobotModel& arm, const Actuation& act, CostIndex index,
                                   const FourierTrajectory& trajectory, int samples,
                                   int sweep_points) {
  arm.Validate();
  act.Validate(arm.dof());
  trajectory.Validate();
  if (trajectory.dof() != arm.dof()) {
    throw std::invalid_argument("trajectory has " + std::to_string(trajectory.dof()) +
                                " joints, the arm " + std::to_string(arm.dof()) + " links");
  }
  if (index == CostIndex::kJT && !act.has_motors()) {
    throw std::invalid_argument("index JT needs motor data on every joint");
  }
  if (act.type == ActuatorType::kRigid) {
    throw std::invalid_argument("the actuator must be sea or pea to choose springs");
  }
  const std::vector<JointSignals> signals = ComputeJointSignals(arm, act, trajectory, samples);
  const std::size_t n = signals.size();
  StiffnessSolution sol;
  sol.integration_samples = samples;
  for (std::size_t j = 0; j < n; ++j) {
    sol.springs.push_back(OptimalSpring(signals[j], act.type, act.joints[j], index).spring);
  }
  sol.comparison.push_back(Evaluate("optimal", signals, act, sol.springs));
  sol.comparison.push_back(
      Evaluate("rigid", signals, act, std::vector<SpringSetting>(n, RigidSetting(act.type))));
  std::vector<SpringSetting> at_min, at_max;
  bool max_available = true;
  for (std::size_t j = 0; j < n; ++j) {
    const JointActuator& a = act.joints[j];
    at_min.push_back(AtStiffness(signals[j], act.type, a, index, a.k_min));
    if (std::isfinite(a.k_max)) {
      at_max.push_back(AtStiffness(signals[j], act.type, a, index, a.k_max));
    } else if (act.type == ActuatorType::kSea) {
      at_max.push_back(RigidSetting(act.type));
    } else {
      max_available = false;
    }
  }
  sol.comparison.push_back(Evaluate("stiffness_min", signals, act, at_min));
  sol.comparison.push_back(max_available ? Evaluate("stiffness_max", signals, act, at_max)
                                         : Unavailable("stiffness_max", n));
  bool any_catalogue = false;
  std::vector<SpringSetting> best_owned;
  for (std::size_t j = 0; j < n; ++j) {
    const JointActuator& a = act.joints[j];
    // A joint without a catalogue keeps its optimal spring.
    SpringSetting best = sol.springs[j];
    double best_value = kInfinity;
    for (double K : a.catalogue) {
      any_catalogue = true;
      const SpringSetting candidate = AtStiffness(signals[j], act.type, a, index, K);
      const double v = JointIndices(signals[j], act.type, a, candidate).Get(index);
      if (v < best_value) {
        best_value = v;
        best = candidate;
      }
    }
    best_owned.push_back(best);
  }
  if (any_catalogue) sol.comparison.push_back(Evaluate("catalogue", signals, act, best_owned));

  sol.per_joint = sol.comparison[0].per_joint;
  sol.indices = sol.comparison[0].total;
  const double rigid = sol.comparison[1].total.Get(index);
  sol.savings_vs_rigid = rigid > 0.0 ? 1.0 - sol.indices.Get(index) / rigid : 0.0;
  for (std::size_t j = 0; j < n; ++j) {
    sol.sweeps.push_back(
        Sweep(signals[j], act.type, act.joints[j], index, sol.springs[j], sweep_points));
  }
  return sol;
}

StiffnessSolution SolveStiffness(const RobotModel& arm, const Actuation& act, CostIndex index,
                                 const FourierTrajectory& trajectory,
                                 const StiffnessOptions& options) {
  const std::string problem = options.Validate();
  if (!problem.empty()) throw std::invalid_argument("stiffness options: " + problem);
  if (options.integration_samples > 0) {
    return SolveStiffnessAt(arm, act, index, trajectory, options.integration_samples,
                            options.sweep_points);
  }
  // Start where the trajectory's own harmonics are resolved several times over, then double:
  // the trapezoidal rule on periodic integrands converges exponentially, so the change between
  // M and 2M bounds the error of M.
  using Clock = std::chrono::steady_clock;
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.time_limit_s));
  const bool limited = options.time_limit_s > 0.0;
  int M = options.min_integration_samples;
  while (M < 8 * (trajectory.harmonics() + 1) && M < options.max_integration_samples) M *= 2;
  StiffnessSolution coarse = SolveStiffnessAt(arm, act, index, trajectory, M, 0);
  while (true) {
    const int next = 2 * M;
    if (limited && Clock::now() > deadline) {
      StiffnessSolution out =
          SolveStiffnessAt(arm, act, index, trajectory, M, options.sweep_points);
      out.relative_change = coarse.relative_change;
      out.converged = false;
      out.timed_out = true;
      return out;
    }
    if (next > options.max_integration_samples) {
      StiffnessSolution out =
          SolveStiffnessAt(arm, act, index, trajectory, M, options.sweep_points);
      out.relative_change = coarse.relative_change;
      out.converged = false;
      return out;
    }
    StiffnessSolution fine = SolveStiffnessAt(arm, act, index, trajectory, next, 0);
    const double change = RelativeChange(coarse, fine, index);
    if (change <= options.convergence_tolerance) {
      StiffnessSolution out =
          SolveStiffnessAt(arm, act, index, trajectory, next, options.sweep_points);
      out.relative_change = change;
      out.converged = true;
      return out;
    }
    fine.relative_change = change;
    coarse = std::move(fine);
    M = next;
  }
}

TrajectorySamples SampleSolution(const RobotModel& arm, const Actuation& act,
                                 const FourierTrajectory& trajectory,
                                 const std::vector<SpringSetting>& springs, int samples) {
  const std::vector<JointSignals> signals = ComputeJointSignals(arm, act, trajectory, samples);
  const int n = arm.dof();
  TrajectorySamples out;
  out.period = trajectory.period;
  out.t.resize(samples);
  for (int k = 0; k < samples; ++k) out.t(k) = trajectory.period * k / samples;
  for (auto* m : {&out.q, &out.dq, &out.ddq, &out.theta, &out.tau, &out.omega}) {
    m->resize(n, samples);
  }
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd tau, omega, theta;
    MotorMotion(signals[j], act.type, springs.at(j), &tau, &omega, &theta);
    out.q.row(j) = signals[j].q.transpose();
    out.dq.row(j) = signals[j].dq.transpose();
    out.ddq.row(j) = signals[j].ddq.transpose();
    out.theta.row(j) = theta.transpose();
    out.tau.row(j) = tau.transpose();
    out.omega.row(j) = omega.transpose();
  }
  return out;
}

}  // namespace springtune
