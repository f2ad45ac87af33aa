// The harmonic continuation (harmonic_continuation.hpp).
#include "harmonic_continuation.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "trajectory_stage.hpp"

namespace springtune::internal {
namespace {

using Clock = std::chrono::steady_clock;

// The harmonic counts after the sinusoid. Automatic: 3, 7, 15, … (2H + 1), capped at
// max_harmonics: an even count adds nothing to a half-wave symmetric task (the pairs 1 = 2,
// 3 = 4, … of Table III), and each stage starts from the last one's optimum, so doubling
// costs fewer stages than counting. A fixed count: that count alone.
std::vector<int> HarmonicSchedule(const OptimizeOptions& options) {
  if (options.harmonics > 0) {
    if (options.harmonics == 1) return {};
    return {options.harmonics};
  }
  std::vector<int> counts;
  for (int H = 3;; H = 2 * H + 1) {
    if (H >= options.max_harmonics) {
      if (options.max_harmonics > 1) counts.push_back(options.max_harmonics);
      break;
    }
    counts.push_back(H);
  }
  return counts;
}

}  // namespace

void ContinueHarmonics(const RobotModel& arm, const Actuation& act, CostIndex index,
                       const TrajectoryTask& task, const std::vector<Waypoint>& wps,
                       const OptimizeOptions& options, Clock::time_point deadline,
                       OptimizeResult* out) {
  OptimizeResult& result = *out;
  OptimizeSummary& sum = result.summary;
  StageSolver opt(arm, act, index, task, wps, options, deadline);
  auto finish = [&] { sum.history = std::move(opt.history_); };

  // The best sinusoid through the waypoints: the start, and the comparison the paper makes.
  Stage best = opt.Run(1, nullptr, SearchSamples(options, index, 1));
  opt.total_iterations_ += best.iterations;
  sum.iterations = best.iterations;
  if (best.usable) {
    result.sinusoid = best.trajectory;
    result.has_sinusoid = true;
    sum.sinusoid_objective = best.objective;
  } else {
    sum.sinusoid_objective = std::numeric_limits<double>::quiet_NaN();
  }
  std::vector<std::pair<int, double>> stages = {{1, best.usable ? best.objective : kNaN}};
  Stage last = best;
  int best_h = 1;
  const bool automatic = options.harmonics == 0;
  for (const int H : HarmonicSchedule(options)) {
    if (last.status == OptimizeStatus::kStopped || last.status == OptimizeStatus::kTimeLimit) break;
    if (automatic && best.usable) {
      // Stop when the next count cannot pay: the model's predicted decrease from the best
      // trajectory so far, padded with the new harmonics (J1, J2); JT has no such model and
      // stops on the last stage's measured improvement instead.
      const double gain = opt.PredictedGain(H, best.trajectory);
      if (std::isfinite(gain) && gain < options.min_improvement * std::fabs(best.objective)) break;
    }
    const Stage st =
        opt.Run(H, best.usable ? &best.trajectory : nullptr, SearchSamples(options, index, H));
    opt.total_iterations_ += st.iterations;
    sum.iterations += st.iterations;
    stages.push_back({H, st.usable ? st.objective : kNaN});
    last = st;
    if (!st.usable) continue;  // more harmonics may meet the constraints
    const double improvement =
        best.usable ? (best.objective - st.objective) / std::max(std::fabs(best.objective), 1e-300)
                    : 1.0;
    if (!best.usable || st.objective < best.objective) {
      best = st;
      best_h = H;
    }
    if (automatic && !opt.has_gain_model() && improvement < options.min_improvement) break;
  }
  if (best.usable &&
      (SearchSamples(options, index, best_h) < GridSamples(options, best_h) ||
       index == CostIndex::kJT) &&
      last.status != OptimizeStatus::kStopped && last.status != OptimizeStatus::kTimeLimit) {
    // The polish: the best stage again on the converged grid, from its own optimum (JT: with
    // the smoothing tightened) — unless the search grid already resolves the objective there.
    double fine = kNaN;
    if (index != CostIndex::kJT && opt.SearchGridResolves(best_h, best, &fine)) {
      best.objective = fine;
      for (auto& stage : stages) {
        if (stage.first == best_h) stage.second = fine;
      }
      if (best_h == 1) sum.sinusoid_objective = fine;
    } else {
      const Stage st = opt.Run(best_h, &best.trajectory, GridSamples(options, best_h), true);
      opt.total_iterations_ += st.iterations;
      sum.iterations += st.iterations;
      last = st;
      if (st.usable) {
        best = st;
        for (auto& stage : stages) {
          if (stage.first == best_h) stage.second = st.objective;
        }
      }
      if (best_h == 1 && st.usable) {
        result.sinusoid = st.trajectory;
        sum.sinusoid_objective = st.objective;
      }
    }
  }
  // Entry h − 1: the best objective met with at most h harmonics (a trajectory with fewer
  // harmonics is one with more, its new coefficients zero), so no count reports worse than a
  // point already found.
  double running = kNaN;
  std::size_t next = 0;
  for (int h = 1; h <= stages.back().first; ++h) {
    while (next < stages.size() && stages[next].first <= h) {
      const double v = stages[next++].second;
      if (std::isfinite(v) && !(running <= v)) running = v;
    }
    sum.objective_by_harmonics.push_back(running);
  }
  if (!best.usable) {
    sum.status =
        last.status == OptimizeStatus::kStopped || last.status == OptimizeStatus::kTimeLimit
            ? last.status
            : OptimizeStatus::kInfeasible;
    sum.message =
        last.message.empty()
            ? "no trajectory meets the waypoints and the joint limits"
            : "no trajectory meets the waypoints and the joint limits (" + last.message + ")";
    sum.constraint_violation = kInfinity;
    finish();
    return;
  }
  result.trajectory = best.trajectory;
  sum.harmonics = best_h;
  sum.objective = best.objective;
  sum.constraint_violation = best.violation;
  // The status says how the search ended; the trajectory is the best feasible one seen.
  sum.status =
      (last.status == OptimizeStatus::kInfeasible || last.status == OptimizeStatus::kFailed)
          ? best.status
          : last.status;
  sum.message = last.message;
  finish();
}

}  // namespace springtune::internal
