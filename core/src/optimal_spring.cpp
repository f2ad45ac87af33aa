// The optimal spring of one joint for a given trajectory (optimal_spring.hpp).
//
// Why the JT minimiser is global. On the sample grid, JT of a joint is
//   JT(s) = w Σ_i [ γ τ_i(s)² + ℓ(P_i(s)) ],   ℓ(x) = η x + (1 − η) max(x, 0),
// with s = u = 1/K for an SEA (τ_i = a_i + b_i u, P_i = τ_i ω_i = (a_i + b_i u)(q̇_i + ḟ_i u))
// and s = p = K q_e for a PEA at fixed K (τ_i = c_i − p, P_i = τ_i q̇_i). Every P_i is a product
// of two affine factors, so its sign changes only at the factors' roots, known exactly. Between
// two consecutive roots (of all samples, sorted) the set of samples with P_i > 0 is fixed and
// JT is one quadratic in s. Sweeping the sorted roots while updating that quadratic's
// coefficients, and minimising each piece exactly on its own interval, visits every piece of
// the bounded interval: the smallest of those minima is the global minimum, whatever the
// number of local minima (O(M log M)). For a PEA, JT is jointly convex in (K, p) (ℓ is convex
// for η <= 1 and τ is affine), so the best-preload function g(K) = min_p JT(K, p) is convex
// and a golden-section search on K cannot stop at a false minimum.
#include "springtune/core/optimal_spring.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include "scalar_minimize.hpp"
#include "springtune/core/indices.hpp"

namespace springtune {
namespace {

using internal::MinimizeByDerivative;
using internal::MinimizeNear;

// ---------- 1-D helpers ----------

// Minimiser of w Σ (r_i + s d_i)² over [lo, hi] (hi may be +∞).
double ClampedLeastSquares(const Eigen::VectorXd& r, const Eigen::VectorXd& d, double lo,
                           double hi) {
  const double dd = d.squaredNorm();
  if (dd <= 0.0) return std::isfinite(lo) ? lo : (std::isfinite(hi) ? hi : 0.0);
  const double s = -r.dot(d) / dd;
  return std::clamp(s, lo, hi);
}

double SumOfSquares(const Eigen::VectorXd& r0, double w) { return w * r0.squaredNorm(); }

// ---------- PEA J1/J2: convex quadratic in (K, p) over the polygon ----------

// Residual r(K, p) = r0 + K φK + p φP, whose weighted sum of squares is the index.
struct LinearResidual {
  Eigen::VectorXd r0, phiK, phiP;
  double w = 0.0;

  double Value(double K, double p) const { return SumOfSquares(r0 + K * phiK + p * phiP, w); }
};

LinearResidual PeaResidual(const JointSignals& s, CostIndex index) {
  LinearResidual r;
  r.w = s.weight;
  if (index == CostIndex::kJ2) {  // τ = a + K q − p
    r.r0 = s.a;
    r.phiK = s.q;
    r.phiP = -Eigen::VectorXd::Ones(s.samples());
  } else {  // τ ω = (a + K q − p) q̇
    r.r0 = s.a.cwiseProduct(s.dq);
    r.phiK = s.q.cwiseProduct(s.dq);
    r.phiP = -s.dq;
  }
  return r;
}

// p range at stiffness K: [K q_e,min, K q_e,max] (a point at K = 0).
std::pair<double, double> PreloadProductRange(const JointActuator& a, double K) {
  if (K == 0.0) return {0.0, 0.0};
  return {K * a.preload_min, K * a.preload_max};
}

SpringOptimum FromKp(double K, double p, double value) {
  SpringOptimum o;
  o.spring.stiffness = K;
  o.spring.preload = K > 0.0 ? p / K : 0.0;
  o.value = value;
  return o;
}

SpringOptimum PeaQuadraticAtK(const LinearResidual& r, const JointActuator& a, double K) {
  const auto [lo, hi] = PreloadProductRange(a, K);
  const Eigen::VectorXd base = r.r0 + K * r.phiK;
  const double p = ClampedLeastSquares(base, r.phiP, lo, hi);
  return FromKp(K, p, r.Value(K, p));
}

SpringOptimum PeaQuadratic(const JointSignals& s, const JointActuator& a, CostIndex index) {
  const LinearResidual r = PeaResidual(s, index);
  SpringOptimum best;
  best.value = kInfinity;
  auto consider = [&](const SpringOptimum& c) {
    if (c.value < best.value) best = c;
  };
  // 1. The stationary point of the 2x2 normal equations, if it lies in the polygon.
  Eigen::Matrix2d A;
  A << r.phiK.squaredNorm(), r.phiK.dot(r.phiP), r.phiK.dot(r.phiP), r.phiP.squaredNorm();
  const Eigen::Vector2d g(-r.phiK.dot(r.r0), -r.phiP.dot(r.r0));
  const Eigen::Vector2d x = A.completeOrthogonalDecomposition().solve(g);
  const double K0 = x(0);
  const double p0 = x(1);
  if (std::isfinite(K0) && std::isfinite(p0) && K0 >= a.k_min && K0 <= a.k_max) {
    const auto [lo, hi] = PreloadProductRange(a, K0);
    if (p0 >= lo && p0 <= hi) consider(FromKp(K0, p0, r.Value(K0, p0)));
  }
  // 2. The edges: K at a bound with p free in its range; q_e at a bound with K free.
  consider(PeaQuadraticAtK(r, a, a.k_min));
  if (std::isfinite(a.k_max)) consider(PeaQuadraticAtK(r, a, a.k_max));
  for (double qe : {a.preload_min, a.preload_max}) {
    // τ-residual with p = K q_e: r0 + K (φK + q_e φP).
    const Eigen::VectorXd d = r.phiK + qe * r.phiP;
    const double K = ClampedLeastSquares(r.r0, d, a.k_min, a.k_max);
    consider(FromKp(K, K * qe, r.Value(K, K * qe)));
  }
  return best;
}

// u = 1/K back to K, returning the bounds themselves (not 1/(1/K)) where u sits on them.
SpringOptimum FromU(double u, double value, const JointActuator& a) {
  SpringOptimum o;
  const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
  const double hi = 1.0 / a.k_min;
  if (u <= lo) {
    o.spring.stiffness = a.k_max;
  } else if (u >= hi) {
    o.spring.stiffness = a.k_min;
  } else {
    o.spring.stiffness = 1.0 / u;
  }
  o.value = value;
  return o;
}

// ---------- JT: exact sweep over a piecewise quadratic ----------

// Per sample: τ_i(s) = t0 + t1 s and P_i(s) = (α0 + α1 s)(β0 + β1 s).
struct SweepTerms {
  Eigen::VectorXd t0, t1, alpha0, alpha1, beta0, beta1;
  double w = 0.0;
  double gamma = 0.0;  // γe / N²
  double eta = 0.0;

  double Value(double s) const {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < t0.size(); ++i) {
      const double tau = t0(i) + t1(i) * s;
      const double P = (alpha0(i) + alpha1(i) * s) * (beta0(i) + beta1(i) * s);
      sum += gamma * tau * tau + (P >= 0.0 ? P : eta * P);
    }
    return w * sum;
  }
};

struct SweepResult {
  double s = 0.0;
  double value = 0.0;
};

// Global minimum of SweepTerms::Value over [lo, hi], both finite.
SweepResult SweepMinimum(const SweepTerms& T, double lo, double hi) {
  const Eigen::Index M = T.t0.size();
  struct Break {
    double s;
    Eigen::Index sample;
  };
  std::vector<Break> breaks;
  breaks.reserve(2 * M);
  auto add_root = [&](double c0, double c1, Eigen::Index i) {
    if (c1 == 0.0) return;
    const double r = -c0 / c1;
    if (r > lo && r < hi) breaks.push_back({r, i});
  };
  for (Eigen::Index i = 0; i < M; ++i) {
    add_root(T.alpha0(i), T.alpha1(i), i);
    add_root(T.beta0(i), T.beta1(i), i);
  }
  std::sort(breaks.begin(), breaks.end(), [](const Break& x, const Break& y) { return x.s < y.s; });

  // Coefficients (c2, c1, c0) of P_i and of the quadratic that holds on the current piece.
  auto P_coeff = [&](Eigen::Index i, double* c2, double* c1, double* c0) {
    *c2 = T.alpha1(i) * T.beta1(i);
    *c1 = T.alpha0(i) * T.beta1(i) + T.alpha1(i) * T.beta0(i);
    *c0 = T.alpha0(i) * T.beta0(i);
  };
  double q2 = 0.0, q1 = 0.0, q0 = 0.0;  // γ Σ τ² + η Σ P
  for (Eigen::Index i = 0; i < M; ++i) {
    double c2, c1, c0;
    P_coeff(i, &c2, &c1, &c0);
    q2 += T.gamma * T.t1(i) * T.t1(i) + T.eta * c2;
    q1 += 2.0 * T.gamma * T.t0(i) * T.t1(i) + T.eta * c1;
    q0 += T.gamma * T.t0(i) * T.t0(i) + T.eta * c0;
  }
  // Positive set on the first piece, judged at its midpoint.
  const double first_end = breaks.empty() ? hi : breaks.front().s;
  const double mid = 0.5 * (lo + first_end);
  std::vector<char> positive(M, 0);
  double s2 = 0.0, s1 = 0.0, s0 = 0.0;  // Σ over the positive set of P_i
  for (Eigen::Index i = 0; i < M; ++i) {
    const double P = (T.alpha0(i) + T.alpha1(i) * mid) * (T.beta0(i) + T.beta1(i) * mid);
    if (P > 0.0) {
      positive[i] = 1;
      double c2, c1, c0;
      P_coeff(i, &c2, &c1, &c0);
      s2 += c2;
      s1 += c1;
      s0 += c0;
    }
  }
  const double k = 1.0 - T.eta;
  SweepResult best{lo, kInfinity};
  auto minimise_piece = [&](double a, double b) {
    const double A = q2 + k * s2;
    const double B = q1 + k * s1;
    const double C = q0 + k * s0;
    auto value = [&](double s) { return T.w * ((A * s + B) * s + C); };
    double cand[3] = {a, b, a};
    int count = 2;
    if (A > 0.0) {
      const double s = -B / (2.0 * A);
      if (s > a && s < b) cand[count++] = s;
    }
    for (int c = 0; c < count; ++c) {
      const double v = value(cand[c]);
      if (v < best.value) best = {cand[c], v};
    }
  };
  double start = lo;
  for (std::size_t b = 0; b <= breaks.size(); ++b) {
    const double end = b < breaks.size() ? breaks[b].s : hi;
    if (end > start || b == breaks.size()) minimise_piece(start, end);
    if (b == breaks.size()) break;
    const Eigen::Index i = breaks[b].sample;
    double c2, c1, c0;
    P_coeff(i, &c2, &c1, &c0);
    const double sign = positive[i] ? -1.0 : 1.0;
    positive[i] = !positive[i];
    s2 += sign * c2;
    s1 += sign * c1;
    s0 += sign * c0;
    start = end;
  }
  // The incremental sums carry rounding: report the exact value at the winner, and compare
  // it with the ends so a rounding artefact can never beat a true bound value.
  best.value = T.Value(best.s);
  for (double end : {lo, hi}) {
    const double v = T.Value(end);
    if (v < best.value) best = {end, v};
  }
  return best;
}

// JT with the spectrally accurate positive-part integral (indices.hpp), as the polish target,
// and its derivative along a direction in which τ moves by dtau and τω by dpower.
double AccurateJT(const JointSignals& s, const MotorModel& motor, const Eigen::VectorXd& tau,
                  const Eigen::VectorXd& omega) {
  const Eigen::VectorXd power = tau.cwiseProduct(omega);
  const double eta = motor.recovery;
  double jt = motor.copper_weight() * s.weight * tau.squaredNorm() + eta * s.weight * power.sum();
  if (eta < 1.0) jt += (1.0 - eta) * PositivePartIntegral(power, s.period);
  return jt;
}

double AccurateJTSlope(const JointSignals& s, const MotorModel& motor, const Eigen::VectorXd& tau,
                       const Eigen::VectorXd& power, const Eigen::VectorXd& dtau,
                       const Eigen::VectorXd& dpower) {
  const double eta = motor.recovery;
  double d = 2.0 * motor.copper_weight() * s.weight * tau.dot(dtau) + eta * s.weight * dpower.sum();
  if (eta < 1.0) d += (1.0 - eta) * PositiveSetIntegral(power, dpower, s.period);
  return d;
}

double SeaAccurateJT(const JointSignals& s, const MotorModel& motor, double u) {
  return AccurateJT(s, motor, s.a + u * s.b, s.dq + u * s.df);
}

double SeaAccurateJTSlope(const JointSignals& s, const MotorModel& motor, double u) {
  const Eigen::VectorXd tau = s.a + u * s.b;
  const Eigen::VectorXd omega = s.dq + u * s.df;
  const Eigen::VectorXd power = tau.cwiseProduct(omega);
  const Eigen::VectorXd dpower = s.b.cwiseProduct(omega) + tau.cwiseProduct(s.df);
  return AccurateJTSlope(s, motor, tau, power, s.b, dpower);
}

// The bracket [x/1.1, 1.1 x] around a sweep optimum, inside [lo, hi]: the trapezoidal and the
// accurate JT differ by O(h²), which moves a smooth minimum by far less than that.
std::pair<double, double> PolishBracket(double x, double lo, double hi) {
  if (x <= 0.0) return {lo, std::min(hi, lo + 1e-3 * (hi - lo))};
  return {std::max(lo, x / 1.1), std::min(hi, x * 1.1)};
}

SpringOptimum SeaJT(const JointSignals& s, const JointActuator& a, bool polish) {
  const MotorModel& motor = *a.motor;
  SweepTerms T;
  T.w = s.weight;
  T.gamma = motor.copper_weight();
  T.eta = motor.recovery;
  T.t0 = s.a;
  T.t1 = s.b;
  T.alpha0 = s.a;
  T.alpha1 = s.b;
  T.beta0 = s.dq;
  T.beta1 = s.df;
  const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
  const double hi = 1.0 / a.k_min;
  const SweepResult r = SweepMinimum(T, lo, hi);
  if (!polish) return FromU(r.s, r.value, a);
  // The sweep's minimum is global for the trapezoidal JT; polish it on the accurate one and
  // keep the polished point only where it is better.
  double u = r.s;
  double best = SeaAccurateJT(s, motor, u);
  const auto [blo, bhi] = PolishBracket(u, lo, hi);
  if (bhi > blo) {
    const double p =
        MinimizeNear([&](double x) { return SeaAccurateJTSlope(s, motor, x); }, u, blo, bhi);
    const double v = SeaAccurateJT(s, motor, p);
    if (v < best) {
      best = v;
      u = p;
    }
  }
  SpringOptimum o = FromU(u, best, a);
  return o;
}

// The accurate JT of a PEA joint as a function of (K, p = K q_e), and its exact minimum in p at
// fixed K: JT is convex in p, so the zero of ∂JT/∂p over p's range is the global minimum.
class PeaAccurateJT {
 public:
  PeaAccurateJT(const JointSignals& s, const JointActuator& a)
      : s_(s), a_(a), motor_(*a.motor), ones_(Eigen::VectorXd::Ones(s.samples())) {}

  double Value(double K, double p) const { return AccurateJT(s_, motor_, Tau(K, p), s_.dq); }

  void Slopes(double K, double p, double* dK, double* dp) const {
    const Eigen::VectorXd tau = Tau(K, p);
    const Eigen::VectorXd power = tau.cwiseProduct(s_.dq);
    *dK = AccurateJTSlope(s_, motor_, tau, power, s_.q, s_.q.cwiseProduct(s_.dq));
    *dp = AccurateJTSlope(s_, motor_, tau, power, -ones_, -s_.dq);
  }

  double BestP(double K) const {
    const auto [lo, hi] = PreloadProductRange(a_, K);
    if (!(hi > lo)) return lo;
    return MinimizeByDerivative(
        [&](double p) {
          double dK, dp;
          Slopes(K, p, &dK, &dp);
          return dp;
        },
        lo, hi);
  }

  // dg/dK of g(K) = min_p JT(K, p) by the envelope theorem: ∂JT/∂K at the inner optimum, plus
  // q_e ∂JT/∂p where that optimum sits on a preload bound p = K q_e.
  double EnvelopeSlope(double K) const {
    const double p = BestP(K);
    double dK, dp;
    Slopes(K, p, &dK, &dp);
    const auto [lo, hi] = PreloadProductRange(a_, K);
    if (p <= lo) return dK + a_.preload_min * dp;
    if (p >= hi) return dK + a_.preload_max * dp;
    return dK;
  }

 private:
  Eigen::VectorXd Tau(double K, double p) const { return s_.a + K * s_.q - p * ones_; }

  const JointSignals& s_;
  const JointActuator& a_;
  const MotorModel& motor_;
  Eigen::VectorXd ones_;
};

SweepTerms PeaTermsAtK(const JointSignals& s, const MotorModel& motor, double K) {
  SweepTerms T;
  T.w = s.weight;
  T.gamma = motor.copper_weight();
  T.eta = motor.recovery;
  const Eigen::Index M = s.samples();
  T.t0 = s.a + K * s.q;
  T.t1 = -Eigen::VectorXd::Ones(M);
  T.alpha0 = T.t0;
  T.alpha1 = T.t1;
  T.beta0 = s.dq;
  T.beta1 = Eigen::VectorXd::Zero(M);
  return T;
}

SpringOptimum PeaJTAtK(const JointSignals& s, const JointActuator& a, double K) {
  const auto [lo, hi] = PreloadProductRange(a, K);
  const SweepTerms T = PeaTermsAtK(s, *a.motor, K);
  const SweepResult r = lo < hi ? SweepMinimum(T, lo, hi) : SweepResult{lo, T.Value(lo)};
  return FromKp(K, r.s, r.value);
}

SpringOptimum PeaJT(const JointSignals& s, const JointActuator& a, bool polish) {
  auto g = [&](double K) { return PeaJTAtK(s, a, K); };
  double lo = a.k_min;
  double hi = a.k_max;
  if (!std::isfinite(hi)) {
    // g is convex: step out geometrically until it rises; the minimum then lies between the
    // point before the last one and the one that rose.
    double step = std::max(a.k_min, 1e-6);
    double before = lo;
    double x = lo;
    double gx = g(x).value;
    for (int it = 0; it < 200 && !std::isfinite(hi); ++it) {
      const double next = x + step;
      const double gn = g(next).value;
      if (gn > gx) {
        lo = before;
        hi = next;
      } else {
        before = x;
        x = next;
        gx = gn;
        step *= 2.0;
      }
    }
    if (!std::isfinite(hi)) {  // still falling after 200 doublings: report the furthest point
      lo = x;
      hi = x;
    }
  }
  // Golden-section search on the convex g over [lo, hi].
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - phi * (hi - lo);
  double x2 = lo + phi * (hi - lo);
  SpringOptimum f1 = g(x1);
  SpringOptimum f2 = g(x2);
  for (int it = 0; it < 200 && (hi - lo) > 1e-12 * std::max(1.0, std::fabs(hi)); ++it) {
    if (f1.value <= f2.value) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - phi * (hi - lo);
      f1 = g(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + phi * (hi - lo);
      f2 = g(x2);
    }
  }
  SpringOptimum best = f1.value <= f2.value ? f1 : f2;
  for (double end : {a.k_min, a.k_max}) {
    if (!std::isfinite(end)) continue;
    const SpringOptimum e = g(end);
    if (e.value < best.value) best = e;
  }
  if (!polish) return best;
  // Polish on the accurate JT, which is convex too: the zero of dg/dK around the sweep's
  // optimum, with the inner optimum in p exact. Keep the polished point only where better.
  const PeaAccurateJT acc(s, a);
  const double K0 = best.spring.stiffness;
  const double p0 = K0 * best.spring.preload;
  const double best_value = acc.Value(K0, p0);
  const auto [klo, khi] = PolishBracket(K0, a.k_min, std::isfinite(a.k_max) ? a.k_max : 1.1 * K0);
  const double K =
      khi > klo ? MinimizeNear([&](double k) { return acc.EnvelopeSlope(k); }, K0, klo, khi) : K0;
  const double p = acc.BestP(K);
  const double v = acc.Value(K, p);
  if (v < best_value) return FromKp(K, p, v);
  best.value = best_value;
  return best;
}

// ---------- SEA J1 and J2 ----------

SpringOptimum SeaJ2(const JointSignals& s, const JointActuator& a) {
  const double F = s.weight * s.b.squaredNorm();
  const double G = 2.0 * s.weight * s.a.dot(s.b);
  const double H = s.weight * s.a.squaredNorm();
  const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
  const double hi = 1.0 / a.k_min;
  double u;
  if (F > 0.0) {
    u = std::clamp(-G / (2.0 * F), lo, hi);
  } else {
    u = G >= 0.0 ? lo : hi;  // J2 linear in u (no f̈): stiffer is better unless G < 0
  }
  return FromU(u, H + (G + F * u) * u, a);
}

SpringOptimum SeaJ1(const JointSignals& s, const JointActuator& a) {
  // τ ω = p0 + p1 u + p2 u², J1(u) = Σ_k c_k u^k.
  const Eigen::VectorXd p0 = s.a.cwiseProduct(s.dq);
  const Eigen::VectorXd p1 = s.a.cwiseProduct(s.df) + s.b.cwiseProduct(s.dq);
  const Eigen::VectorXd p2 = s.b.cwiseProduct(s.df);
  const double w = s.weight;
  const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
  const double hi = 1.0 / a.k_min;
  // On the scaled variable x ∈ [0, 1], u = lo + (hi − lo) x, the cubic is well conditioned
  // however small K_min is.
  const double span = hi - lo;
  const Eigen::VectorXd e0 = p0 + lo * p1 + lo * lo * p2;
  const Eigen::VectorXd e1 = span * (p1 + 2.0 * lo * p2);
  const Eigen::VectorXd e2 = span * span * p2;
  const double c0 = w * e0.squaredNorm();
  const double c1 = 2.0 * w * e0.dot(e1);
  const double c2 = w * (e1.squaredNorm() + 2.0 * e0.dot(e2));
  const double c3 = 2.0 * w * e1.dot(e2);
  const double c4 = w * e2.squaredNorm();
  auto J = [&](double x) { return (((c4 * x + c3) * x + c2) * x + c1) * x + c0; };
  double roots[3];
  const int count = RealCubicRoots(4.0 * c4, 3.0 * c3, 2.0 * c2, c1, roots);
  double best_x = 0.0;
  double best = J(0.0);
  auto consider = [&](double x) {
    const double v = J(x);
    if (v < best) {
      best = v;
      best_x = x;
    }
  };
  consider(1.0);
  for (int i = 0; i < count; ++i) {
    if (roots[i] > 0.0 && roots[i] < 1.0) consider(roots[i]);
  }
  const double u = lo + span * best_x;
  return FromU(u, best, a);
}

}  // namespace

int RealCubicRoots(double c3, double c2, double c1, double c0, double roots[3]) {
  auto poly = [&](double x) { return ((c3 * x + c2) * x + c1) * x + c0; };
  auto slope = [&](double x) { return (3.0 * c3 * x + 2.0 * c2) * x + c1; };
  int count = 0;
  const double scale = std::max({std::fabs(c3), std::fabs(c2), std::fabs(c1), std::fabs(c0)});
  if (scale == 0.0) return 0;
  if (c3 != 0.0) {
    // Eigenvalues of the companion matrix (Eigen balances it): robust for any coefficients.
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    C(0, 0) = -c2 / c3;
    C(0, 1) = -c1 / c3;
    C(0, 2) = -c0 / c3;
    C(1, 0) = 1.0;
    C(2, 1) = 1.0;
    if (C.allFinite()) {
      const Eigen::Vector3cd ev = C.eigenvalues();
      for (int i = 0; i < 3; ++i) {
        const double re = ev(i).real();
        if (std::fabs(ev(i).imag()) <= 1e-7 * std::max(1.0, std::fabs(re))) roots[count++] = re;
      }
    }
  }
  if (c3 == 0.0 || count == 0) {
    if (c3 == 0.0 && c2 != 0.0) {
      const double disc = c1 * c1 - 4.0 * c2 * c0;
      if (disc >= 0.0) {
        const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
        roots[count++] = q / c2;
        if (q != 0.0) roots[count++] = c0 / q;
      }
    } else if (c3 == 0.0 && c1 != 0.0) {
      roots[count++] = -c0 / c1;
    }
  }
  for (int i = 0; i < count; ++i) {  // Newton polish on the original polynomial
    double x = roots[i];
    for (int it = 0; it < 8; ++it) {
      const double d = slope(x);
      if (d == 0.0) break;
      const double nx = x - poly(x) / d;
      if (!std::isfinite(nx)) break;
      if (std::fabs(poly(nx)) > std::fabs(poly(x))) break;
      x = nx;
    }
    roots[i] = x;
  }
  return count;
}

SpringOptimum OptimalSpring(const JointSignals& s, ActuatorType type, const JointActuator& actuator,
                            CostIndex index, bool polish_jt) {
  if (index == CostIndex::kJT && !actuator.motor) {
    throw std::invalid_argument("OptimalSpring: index JT needs the joint's motor data");
  }
  if (type == ActuatorType::kSea) {
    switch (index) {
      case CostIndex::kJ1:
        return SeaJ1(s, actuator);
      case CostIndex::kJ2:
        return SeaJ2(s, actuator);
      case CostIndex::kJT:
        return SeaJT(s, actuator, polish_jt);
    }
  }
  if (type == ActuatorType::kPea) {
    if (!std::isfinite(actuator.preload_min) || !std::isfinite(actuator.preload_max)) {
      throw std::invalid_argument("OptimalSpring: a PEA needs finite preload bounds");
    }
    if (index == CostIndex::kJT) return PeaJT(s, actuator, polish_jt);
    return PeaQuadratic(s, actuator, index);
  }
  throw std::invalid_argument("OptimalSpring: a rigid joint has no spring to choose");
}

SpringOptimum BestPreload(const JointSignals& s, const JointActuator& actuator, CostIndex index,
                          double stiffness) {
  if (index == CostIndex::kJT) {
    if (!actuator.motor) throw std::invalid_argument("BestPreload: JT needs motor data");
    const PeaAccurateJT acc(s, actuator);
    const double p = acc.BestP(stiffness);
    return FromKp(stiffness, p, acc.Value(stiffness, p));
  }
  return PeaQuadraticAtK(PeaResidual(s, index), actuator, stiffness);
}

}  // namespace springtune
