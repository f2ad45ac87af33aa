// The stiffness-only problem of a given trajectory (stiffness_solver.hpp).
#include "springtune/core/stiffness_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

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

// The J(K) sweep's log grid runs over [lower, upper]: the stiffness bounds, an unbounded K_max
// replaced by a decade above the optimum, and the optimum always inside.
std::pair<double, double> SweepRange(const JointActuator& a, const SpringSetting& optimum) {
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
  return {lower, upper};
}

StiffnessSweep Sweep(const JointSignals& s, ActuatorType type, const JointActuator& a,
                     CostIndex index, const SpringSetting& optimum, int points) {
  StiffnessSweep sweep;
  if (points <= 0) return sweep;
  const auto [lower, upper] = SweepRange(a, optimum);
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

// An index that the spring cancels down to a small part of the rigid arm's (a resonant spring,
// J2 exactly 0 without damping) is computed from terms as large as the rigid arm's, so its
// rounding is a few ulps of that: a change below this share of the rigid index is rounding, not
// an unresolved grid. Judged against the rigid index alone, such a change could
// never fall below the tolerance, and the grid doubled to its largest size (issue 18's fuzzer:
// fig3_single_joint without damping, 65,536 samples for indices of 1e-16).
constexpr double kRoundingOfRigid = 64.0 * std::numeric_limits<double>::epsilon();

// The change of every index of every configuration between two grids, relative to the index
// (or, for a near-zero one, to the rigid arm's scale); changes within the rounding of the rigid
// index count as none.
double RelativeChange(const StiffnessSolution& a, const StiffnessSolution& b) {
  double worst = 0.0;
  for (std::size_t e = 0; e < a.comparison.size(); ++e) {
    const IndexSet& x = a.comparison[e].total;
    const IndexSet& y = b.comparison[e].total;
    const IndexSet& rigid = b.comparison[1].total;
    for (CostIndex i : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
      const double u = x.Get(i);
      const double v = y.Get(i);
      if (!std::isfinite(u) || !std::isfinite(v)) continue;
      const double r = std::fabs(rigid.Get(i));
      if (std::fabs(u - v) <= kRoundingOfRigid * r) continue;
      // Indices near zero (a resonant spring) are judged against the rigid arm's scale.
      const double scale = std::max(std::fabs(v), 1e-12 * r);
      if (scale > 0.0) worst = std::max(worst, std::fabs(u - v) / scale);
    }
  }
  return worst;
}

// Below this relative change a doubling that changes the indices no less than the one before
// has reached the indices' rounding: an optimum that the spring cancels to a millionth of the
// rigid torque (a damping of 5,000 on a 50 g link, issue 18) moves by rounding amplified by
// that cancellation, some 1e-9, whatever the grid. Resolving integrals shrink by orders of
// magnitude a doubling (the trapezoidal rule on periodic integrands converges exponentially).
constexpr double kStagnationLevel = 1e-6;

// One grid's solution without the sweep, with what it needs to add the sweep and what it cost.
struct Grid {
  std::vector<JointSignals> signals;
  StiffnessSolution solution;
  double seconds = 0.0;            // the whole evaluation
  double seconds_per_point = 0.0;  // of one configuration: each sweep point is one
};

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Grid EvaluateGrid(const RobotModel& arm, const Actuation& act, CostIndex index,
                  const FourierTrajectory& trajectory, int samples) {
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
  const auto start = Clock::now();
  Grid grid;
  grid.signals = ComputeJointSignals(arm, act, trajectory, samples);
  const std::vector<JointSignals>& signals = grid.signals;
  const std::size_t n = signals.size();
  StiffnessSolution& sol = grid.solution;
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
  grid.seconds = SecondsSince(start);
  // What one point of the sweep costs on this grid, timed on its middle point: the sweep is
  // most of a grid's work (64 points against 5 configurations), and its points cost more than
  // the bounds' where the power crosses zero more often.
  const auto point_start = Clock::now();
  for (std::size_t j = 0; j < n; ++j) {
    const auto [lower, upper] = SweepRange(act.joints[j], sol.springs[j]);
    const double K = std::sqrt(lower * upper);
    JointIndices(signals[j], act.type, act.joints[j],
                 AtStiffness(signals[j], act.type, act.joints[j], index, K));
  }
  grid.seconds_per_point = SecondsSince(point_start);
  return grid;
}

// The grid's solution with its J(K) sweeps, on the grid's own signals.
StiffnessSolution WithSweeps(Grid grid, const Actuation& act, CostIndex index, int points) {
  StiffnessSolution sol = std::move(grid.solution);
  for (std::size_t j = 0; j < grid.signals.size(); ++j) {
    sol.sweeps.push_back(
        Sweep(grid.signals[j], act.type, act.joints[j], index, sol.springs[j], points));
  }
  return sol;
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
  return WithSweeps(EvaluateGrid(arm, act, index, trajectory, samples), act, index, sweep_points);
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
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(options.time_limit_s));
  const bool limited = options.time_limit_s > 0.0;
  int M = options.min_integration_samples;
  while (M < 8 * (trajectory.harmonics() + 1) && M < options.max_integration_samples) M *= 2;
  Grid coarse = EvaluateGrid(arm, act, index, trajectory, M);
  double last_change = 0.0;  // of the doubling that gave `coarse` (none yet: 0)
  bool doubled = false;
  auto answer = [&](Grid grid, double change, bool converged, bool timed_out) {
    StiffnessSolution out = WithSweeps(std::move(grid), act, index, options.sweep_points);
    out.relative_change = change;
    out.converged = converged;
    out.timed_out = timed_out;
    return out;
  };
  while (true) {
    const int next = 2 * M;
    if (next > options.max_integration_samples) {
      return answer(std::move(coarse), last_change, false, false);
    }
    // The limit is honoured by not starting what cannot end within it: the next grid and its
    // sweep. They cost up to four times this grid's: JT's positive part searches the roots of
    // its interpolant at every crossing over every harmonic, both ∝ M (up to the cap of
    // PositiveSetIntegral; measured at 900 rad: 4.7x from 256 to 512 samples, then 2x). The
    // middle point of the sweep costs about half of an average one (0.45 against 0.86 ms at 256
    // samples). Checking only before each grid overran a limit by the last grid and a second
    // evaluation of it with its sweep (a limit of 0.2 s took 0.64 s; under load, past the
    // fuzzer's 20 s).
    const double next_cost =
        4.4 * (coarse.seconds + 2.0 * options.sweep_points * coarse.seconds_per_point);
    if (limited && Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                      std::chrono::duration<double>(next_cost)) >
                       deadline) {
      return answer(std::move(coarse), last_change, false, true);
    }
    Grid fine = EvaluateGrid(arm, act, index, trajectory, next);
    const double change = RelativeChange(coarse.solution, fine.solution);
    if (change <= options.convergence_tolerance)
      return answer(std::move(fine), change, true, false);
    if (doubled && change <= kStagnationLevel && change >= last_change) {
      return answer(std::move(fine), change, false, false);
    }
    last_change = change;
    doubled = true;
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
