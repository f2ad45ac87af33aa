// One stage of the harmonic continuation (trajectory_stage.hpp).
#include "trajectory_stage.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "harmonic_continuation.hpp"
#include "newton_solver.hpp"
#include "springtune/core/kinematics.hpp"

namespace springtune::internal {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

OptimizeStatus FromNlp(NlpStatus s) {
  switch (s) {
    case NlpStatus::kSolved:
      return OptimizeStatus::kSolved;
    case NlpStatus::kAcceptable:
      return OptimizeStatus::kAcceptable;
    case NlpStatus::kIterationLimit:
      return OptimizeStatus::kIterationLimit;
    case NlpStatus::kTimeLimit:
      return OptimizeStatus::kTimeLimit;
    case NlpStatus::kStopped:
      return OptimizeStatus::kStopped;
    case NlpStatus::kInfeasible:
      return OptimizeStatus::kInfeasible;
    case NlpStatus::kFailed:
      return OptimizeStatus::kFailed;
  }
  return OptimizeStatus::kFailed;
}

}  // namespace

int GridSamples(const OptimizeOptions& options, int harmonics) {
  if (options.samples > 0) return options.samples;
  int M = 64;
  while (M < 16 * (harmonics + 1)) M *= 2;
  return M;
}

int SearchSamples(const OptimizeOptions& options, CostIndex index, int harmonics) {
  if (options.samples > 0 || index == CostIndex::kJT) return GridSamples(options, harmonics);
  int M = 32;
  while (M < 4 * (harmonics + 1)) M *= 2;
  return std::min(M, GridSamples(options, harmonics));
}

StageSolver::Reduced StageSolver::Reduce(int H, int samples) const {
  Reduced r{CoOptimizationObjective(arm_, act_, index_, task_.period, H, samples,
                                    half_wave() && samples % 2 == 0),
            {},
            {},
            {},
            {},
            {}};
  const CoOptimizationObjective& obj = r.obj;
  LinearEqualities(obj, wps_, &r.A, &r.b);
  if (half_wave()) {
    // The symmetric trajectories: offset c, no even harmonic.
    const int P = obj.coefficients_per_joint();
    std::vector<std::pair<int, double>> fixed;  // (coefficient, value)
    for (int j = 0; j < obj.dof(); ++j) {
      fixed.push_back({j * P, (*centre_)(j)});
      for (int k = 2; k <= H; k += 2) {
        fixed.push_back({j * P + k, 0.0});
        fixed.push_back({j * P + H + k, 0.0});
      }
    }
    const Eigen::Index rows = r.A.rows();
    r.A.conservativeResize(rows + static_cast<Eigen::Index>(fixed.size()), Eigen::NoChange);
    r.b.conservativeResize(r.A.rows());
    r.A.bottomRows(static_cast<Eigen::Index>(fixed.size())).setZero();
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      r.A(rows + static_cast<Eigen::Index>(i), fixed[i].first) = 1.0;
      r.b(rows + static_cast<Eigen::Index>(i)) = fixed[i].second;
    }
  }
  // Harmonic k moves q̈ by k² and f̈ by k⁴ times as much as harmonic 1: the free variables are
  // the coefficients scaled by k^p, which conditions the problem for the quasi-Newton method
  // (measured: bench/optimize_bench).
  const int P = obj.coefficients_per_joint();
  Eigen::VectorXd D = Eigen::VectorXd::Ones(obj.num_coefficients());
  for (int j = 0; j < obj.dof(); ++j) {
    for (int k = 1; k <= H; ++k) {
      D(j * P + k) = D(j * P + H + k) = std::pow(static_cast<double>(k), -scaling_power_);
    }
  }
  r.x0 = Eigen::VectorXd::Zero(obj.num_coefficients());
  r.Z = D.asDiagonal();
  if (r.A.rows() > 0) {
    // The null space of A D from a rank-revealing QR of its transpose, the particular
    // solution of least norm from a complete orthogonal decomposition (both cheaper than an
    // SVD on these few dense rows).
    const Eigen::MatrixXd AD = r.A * D.asDiagonal();
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(AD.transpose());
    qr.setThreshold(1e-10);
    const Eigen::Index N = obj.num_coefficients();
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(N, N);
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(AD);
    cod.setThreshold(1e-10);
    r.x0 = D.asDiagonal() * cod.solve(r.b);
    const double residual = (r.A * r.x0 - r.b).cwiseAbs().maxCoeff();
    if (residual > 1e-9 * (1.0 + r.b.cwiseAbs().maxCoeff())) {
      r.infeasible = "no trajectory with " + std::to_string(H) +
                     " harmonic(s) passes through the waypoints (residual " + Num(residual) + ")";
    }
    r.Z = D.asDiagonal() * Q.rightCols(N - qr.rank());
  }
  return r;
}

std::optional<Eigen::VectorXd> StageSolver::HalfWaveCentre() const {
  const double T = task_.period;
  if (wps_.empty()) return std::nullopt;
  std::optional<Eigen::VectorXd> centre;
  for (const Waypoint& w : wps_) {
    if (!w.q) return std::nullopt;
    const double mirror_time = std::fmod(w.time + 0.5 * T, T);
    const Waypoint* mate = nullptr;
    for (const Waypoint& v : wps_) {
      const double dt = std::fabs(v.time - mirror_time);
      if (v.q && std::min(dt, T - dt) <= 1e-12 * T) mate = &v;
    }
    if (!mate || mate->rest != w.rest) return std::nullopt;
    const Eigen::VectorXd c = 0.5 * (*w.q + *mate->q);
    if (!centre) {
      centre = c;
    } else if ((*centre - c).cwiseAbs().maxCoeff() > 1e-12 * (1.0 + c.cwiseAbs().maxCoeff())) {
      return std::nullopt;
    }
  }
  for (int j = 0; j < static_cast<int>(task_.joint_limits.size()); ++j) {
    const JointLimit& l = task_.joint_limits[j];
    if (!std::isfinite(l.min) && !std::isfinite(l.max)) continue;
    if (!std::isfinite(l.min) || !std::isfinite(l.max) ||
        std::fabs(l.min + l.max - 2.0 * (*centre)(j)) >
            1e-12 * (1.0 + std::fabs(l.min) + std::fabs(l.max))) {
      return std::nullopt;
    }
  }
  const int n = arm_.dof();
  const int H = 3;
  CoOptimizationObjective obj(arm_, act_, index_, T, H, 64);
  for (int trial = 0; trial < 2; ++trial) {
    FourierTrajectory t;
    t.period = T;
    t.offset = *centre;
    t.cos_coeff.resize(n, H);
    t.sin_coeff.resize(n, H);
    for (int j = 0; j < n; ++j) {
      t.offset(j) += 0.1 * std::sin(1.3 * j + 0.7 * trial);
      for (int k = 0; k < H; ++k) {
        t.cos_coeff(j, k) = 0.4 / (k + 1) * std::sin(1.7 * j + 2.3 * k + trial + 0.5);
        t.sin_coeff(j, k) = 0.4 / (k + 1) * std::cos(0.9 * j + 1.1 * k + 2.0 * trial);
      }
    }
    FourierTrajectory mirror = t;  // 2c − q(t + T/2): harmonic k changes sign (−1)^(k+1)
    mirror.offset = 2.0 * *centre - t.offset;
    for (int k = 0; k < H; ++k) {
      const double sign = (k + 1) % 2 == 0 ? -1.0 : 1.0;
      mirror.cos_coeff.col(k) *= sign;
      mirror.sin_coeff.col(k) *= sign;
    }
    const double a = obj.ExactValue(obj.FromTrajectory(t));
    const double b = obj.ExactValue(obj.FromTrajectory(mirror));
    if (!(std::fabs(a - b) <= 1e-9 * std::fabs(a))) return std::nullopt;
  }
  return centre;
}

bool StageSolver::SearchGridResolves(int H, const Stage& stage, double* fine) const {
  const bool limits =
      !task_.torque_limit.empty() || !task_.speed_limit.empty() ||
      std::any_of(task_.joint_limits.begin(), task_.joint_limits.end(),
                  [](const JointLimit& l) { return std::isfinite(l.min) || std::isfinite(l.max); });
  if (limits) return false;
  const int M = GridSamples(options_, H);
  const CoOptimizationObjective obj(arm_, act_, index_, task_.period, H, M,
                                    half_wave() && M % 2 == 0);
  *fine = obj.ExactValue(obj.FromTrajectory(stage.trajectory));
  return std::fabs(*fine - stage.objective) <= 1e-9 * std::fabs(*fine);
}

double StageSolver::PredictedGain(int H, const FourierTrajectory& at) {
  if (!has_gain_model()) return kNaN;
  const int samples = SearchSamples(options_, index_, H);
  predicted_.emplace(Reduce(H, samples));
  predicted_key_ = {H, samples};
  const Reduced& r = *predicted_;
  if (!r.infeasible.empty() || r.Z.cols() == 0) return kNaN;
  const Eigen::VectorXd y = r.Z.colPivHouseholderQr().solve(r.obj.FromTrajectory(at) - r.x0);
  Eigen::VectorXd gx;
  Eigen::MatrixXd Gx;
  r.obj.Evaluate(r.x0 + r.Z * y, &gx, nullptr, &Gx);
  const Eigen::VectorXd g = r.Z.transpose() * gx;
  Eigen::MatrixXd G = r.Z.transpose() * Gx * r.Z;
  G.diagonal().array() += 1e-12 * std::max(G.diagonal().cwiseAbs().maxCoeff(), 1e-300);
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(G);
  if (ldlt.info() != Eigen::Success) return kNaN;
  return 0.5 * g.dot(ldlt.solve(g));
}

NlpOutcome StageSolver::Solve(const Reduced& reduced, CoOptimizationNlp& nlp,
                              const Eigen::VectorXd& y0, int H, bool polish,
                              double tolerance_factor) {
  const CoOptimizationObjective& obj = reduced.obj;
  NlpOutcome out;
  const double remaining = std::chrono::duration<double>(deadline_ - Clock::now()).count();
  if (remaining <= 0.0) {
    out.status = NlpStatus::kTimeLimit;
    out.message = "time limit reached";
    out.x = y0;
    return out;
  }
  NlpSettings settings;
  settings.max_iterations = options_.max_iterations;
  settings.tolerance = std::min(options_.tolerance * tolerance_factor, 1e-2);
  settings.time_limit_s = remaining;
  // Indices span many decades (J2 of a small arm is ~1e-3): scale by the start's value so
  // that the tolerances mean the same for every task.
  const double start_value = std::fabs(obj.Evaluate(reduced.x0 + reduced.Z * y0, nullptr));
  settings.objective_scale = start_value > 0.0 ? 1.0 / start_value : 1.0;
  int base = total_iterations_ + stage_iterations_;
  const int samples = obj.samples() * (obj.half_wave() ? 2 : 1);
  settings.on_iteration = [&](int iter, double f, double inf) {
    const IterationInfo info{H, base + iter, f, inf, samples};
    if (history_.size() < OptimizeSummary::kMaxHistory) history_.push_back(info);
    if (!options_.on_iteration) return true;
    return options_.on_iteration(info);
  };
  bool solved = false;
  int newton_iterations = 0;
  Eigen::VectorXd ipopt_start = y0;
  CoOptimizationNlp equalities(obj, arm_, task_, wps_, reduced.x0, reduced.Z, false);
  // The secant term, measured (bench_optimize, examples/): NL2SOL's adaptive choice for
  // J1 and J2 (Table III, automatic harmonics: 20 iterations against 34 with the term
  // always and 25 without; the UR5 example: 52 against 87 without, the same optimum);
  // always for the smoothed JT, whose model lacks the kink's cross terms (the JT
  // pick-and-place: 191 iterations against 300 adaptive).
  settings.secant =
      index_ == CostIndex::kJT ? NlpSettings::Secant::kAlways : NlpSettings::Secant::kAdaptive;
  std::function<bool(const Eigen::VectorXd&)> inside;
  if (nlp.num_limit_rows() > 0) {
    inside = [&](const Eigen::VectorXd& yy) {
      return nlp.LimitViolation(yy) <= kFeasibilityTolerance;
    };
  }
  out = internal::SolveWithNewton(equalities, y0, settings, inside);
  newton_iterations = out.iterations;
  solved = out.status != NlpStatus::kInfeasible && out.status != NlpStatus::kFailed;
  if (out.status == NlpStatus::kInfeasible && out.message == internal::kLimitBinds) {
    ipopt_start = out.x;
    if (polish && nlp.MaxViolation(out.x) <= kFeasibilityTolerance) {
      // A polish that already meets the limits on the converged grid keeps its point
      // rather than call Ipopt for digits the search grid resolved.
      solved = true;
      out.status = NlpStatus::kSolved;
      out.message = "the search grid's optimum meets the limits on the converged grid";
    }
  }
  if (!solved) {
    base += newton_iterations + (newton_iterations > 0 ? 1 : 0);
    out = internal::SolveWithIpopt(nlp, ipopt_start, settings);
    out.iterations += newton_iterations;
  }
  stage_iterations_ += out.iterations + 1;
  return out;
}

Stage StageSolver::Run(int H, const FourierTrajectory* start, int samples, bool polish) {
  Stage st;
  stage_iterations_ = 0;
  Reduced reduced = predicted_ && predicted_key_ == std::pair{H, samples} ? std::move(*predicted_)
                                                                          : Reduce(H, samples);
  predicted_.reset();
  if (!reduced.infeasible.empty()) {
    st.status = OptimizeStatus::kInfeasible;
    st.message = reduced.infeasible;
    return st;
  }
  const CoOptimizationObjective& obj = reduced.obj;
  const Eigen::MatrixXd& A = reduced.A;
  const Eigen::VectorXd& b = reduced.b;
  const Eigen::VectorXd& x0 = reduced.x0;
  const Eigen::MatrixXd& Z = reduced.Z;
  const int P = obj.coefficients_per_joint();
  Eigen::VectorXd y0 = Eigen::VectorXd::Zero(Z.cols());
  if (start && Z.cols() > 0) {
    y0 = Z.colPivHouseholderQr().solve(obj.FromTrajectory(*start) - x0);
  } else if (Z.cols() > 0) {
    y0 = CartesianSeed(obj, x0, Z);
  }
  if (epsilon_ == 0.0 && index_ == CostIndex::kJT) {
    // 1 % of the peak mechanical power at the start: the smoothing's bias is a fraction of
    // that (the reported JT is exact anyway), and its curvature stays moderate.
    // A start at rest (Cartesian waypoints of a long arm start from q = 0) has no power at
    // all: the scale is then that of a half-radian swing of every joint.
    Eigen::VectorXd swing = Eigen::VectorXd::Zero(obj.num_coefficients());
    for (int j = 0; j < obj.dof(); ++j) swing(j * P + 1) = 0.5;
    epsilon_ = 1e-2 * std::max(obj.PowerScale(x0 + Z * y0), obj.PowerScale(swing));
  }
  reduced.obj.SetSmoothing(epsilon_);
  const Eigen::VectorXd x_start = x0 + Z * y0;
  const double start_objective = obj.ExactValue(x_start);
  CoOptimizationNlp nlp(obj, arm_, task_, wps_, x0, Z);
  Eigen::VectorXd y = y0;
  if (Z.cols() > 0 && nlp.num_constraints() + Z.cols() > 0) {
    const NlpOutcome out = Solve(reduced, nlp, y0, H, polish);
    st.iterations = out.iterations;
    st.status = FromNlp(out.status);
    st.message = out.message;
    y = out.x;
    if (index_ == CostIndex::kJT && polish && out.status == NlpStatus::kSolved) {
      // Tighten the smoothing (ε/10 a round, from the last optimum) while its bias, the
      // smoothed JT less the exact one, is at least min_improvement of the objective: a
      // smaller bias cannot move the optimum by more.
      double eps = epsilon_;
      double exact = obj.ExactValue(x0 + Z * y);
      for (int round = 0; round < 3; ++round) {
        const double bias = obj.Evaluate(x0 + Z * y, nullptr) - exact;
        if (!(std::fabs(bias) >= options_.min_improvement * std::fabs(exact))) break;
        eps *= 0.1;
        reduced.obj.SetSmoothing(eps);
        CoOptimizationNlp tighter(obj, arm_, task_, wps_, x0, Z);
        const NlpOutcome next = Solve(reduced, tighter, y, H, polish);
        st.iterations += next.iterations;
        if (next.status != NlpStatus::kSolved) break;
        const double next_exact = obj.ExactValue(x0 + Z * next.x);
        if (!(next_exact < exact) || tighter.MaxViolation(next.x) > kFeasibilityTolerance) break;
        exact = next_exact;
        y = next.x;
      }
      reduced.obj.SetSmoothing(epsilon_);
    }
  } else {
    st.status = OptimizeStatus::kSolved;
    st.message = "the waypoints determine the trajectory";
  }
  Eigen::VectorXd x = x0 + Z * y;
  auto violation = [&](const Eigen::VectorXd& yy, const Eigen::VectorXd& xx) {
    return std::max(nlp.MaxViolation(yy), A.rows() > 0 ? (A * xx - b).cwiseAbs().maxCoeff() : 0.0);
  };
  st.violation = violation(y, x);
  st.objective = obj.ExactValue(x);
  if (start) {
    // Never end worse than the warm start (an iteration or time limit can stop Ipopt on a
    // worse or infeasible point): keep the start where it is feasible and better.
    const double vs = violation(y0, x_start);
    if (vs <= kFeasibilityTolerance &&
        (st.violation > kFeasibilityTolerance || !(st.objective <= start_objective))) {
      x = x_start;
      st.violation = vs;
      st.objective = start_objective;
    }
  }
  st.trajectory = obj.ToTrajectory(x);
  st.usable = st.violation <= kFeasibilityTolerance && std::isfinite(st.objective) &&
              st.status != OptimizeStatus::kFailed;
  if (st.status == OptimizeStatus::kInfeasible && st.usable) st.status = OptimizeStatus::kSolved;
  return st;
}

Eigen::VectorXd StageSolver::CartesianSeed(const CoOptimizationObjective& obj,
                                           const Eigen::VectorXd& x0,
                                           const Eigen::MatrixXd& Z) const {
  const int n = obj.dof();
  const int P = obj.coefficients_per_joint();
  const int dims = arm_.point_dimension();
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> rhs;
  Eigen::VectorXd start = Eigen::VectorXd::Zero(n);
  for (int j = 0; j < n && j < static_cast<int>(task_.joint_limits.size()); ++j) {
    const JointLimit& l = task_.joint_limits[j];
    if (std::isfinite(l.min) && std::isfinite(l.max)) start(j) = 0.5 * (l.min + l.max);
  }
  for (const Waypoint& w : wps_) {
    if (!w.point || w.q) continue;
    Eigen::VectorXd q = start;
    for (int iter = 0; iter < 100; ++iter) {
      const Eigen::VectorXd e = (*w.point - TipPosition(arm_, q)).head(dims);
      if (e.norm() < 1e-10) break;
      const Eigen::MatrixXd J = TipJacobian(arm_, q).topRows(dims);
      const double lambda = 1e-4 + e.squaredNorm();
      const Eigen::MatrixXd JJt =
          J * J.transpose() + lambda * Eigen::MatrixXd::Identity(dims, dims);
      q += J.transpose() * JJt.ldlt().solve(e);
      for (int j = 0; j < n && j < static_cast<int>(task_.joint_limits.size()); ++j) {
        q(j) = std::clamp(q(j), task_.joint_limits[j].min, task_.joint_limits[j].max);
      }
    }
    const Eigen::RowVectorXd b0 = obj.Basis(w.time, 0);
    for (int j = 0; j < n; ++j) {
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(obj.num_coefficients());
      row.segment(j * P, P) = b0;
      rows.push_back(row);
      rhs.push_back(q(j));
    }
  }
  if (rows.empty()) return Eigen::VectorXd::Zero(Z.cols());
  Eigen::MatrixXd A(static_cast<Eigen::Index>(rows.size()), obj.num_coefficients());
  Eigen::VectorXd b(A.rows());
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    A.row(r) = rows[static_cast<std::size_t>(r)];
    b(r) = rhs[static_cast<std::size_t>(r)];
  }
  return (A * Z).completeOrthogonalDecomposition().solve(b - A * x0);
}

}  // namespace springtune::internal
