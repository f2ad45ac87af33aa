// Cost indices of one joint (indices.hpp), and the spectrally accurate integral of a positive
// part that JT needs.
#include "springtune/core/indices.hpp"

#include "springtune/core/model.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <unsupported/Eigen/FFT>
#include <vector>

namespace springtune {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;
// Crossings × kept harmonics beyond which PositiveSetIntegral sums the grid instead: 2e5 is
// a few ms a call; the examples need at most 9,728 (urdf_three_dof_optimize.json).
constexpr double kMaxCrossingWork = 2e5;

// Real trigonometric interpolant of uniform samples of one period:
//   x(t) = A_0 + Σ_{k=1..K} (A_k cos kΩt + B_k sin kΩt) [+ A_ny cos(M/2 Ωt) for even M].
class TrigInterpolant {
 public:
  TrigInterpolant(const Eigen::VectorXd& x, double period) : period_(period) {
    const int M = static_cast<int>(x.size());
    omega_ = kTwoPi / period;
    std::vector<double> in(x.data(), x.data() + M);
    std::vector<std::complex<double>> X;
    // Plans (twiddles) are cached per size inside the object: keep one per thread.
    thread_local Eigen::FFT<double> fft;
    fft.fwd(X, in);
    const int K = (M - 1) / 2;
    a0_ = X[0].real() / M;
    a_.resize(K);
    b_.resize(K);
    for (int k = 1; k <= K; ++k) {
      a_[k - 1] = 2.0 * X[k].real() / M;
      b_[k - 1] = -2.0 * X[k].imag() / M;
    }
    nyquist_ = (M % 2 == 0) ? X[M / 2].real() / M : 0.0;
    half_ = M / 2;
    // Harmonics below rounding of the largest one only cost time in Eval: drop them.
    double largest = std::fabs(a0_);
    for (int k = 0; k < K; ++k) largest = std::max(largest, std::fabs(a_[k]) + std::fabs(b_[k]));
    int keep = K;
    while (keep > 0 && std::fabs(a_[keep - 1]) + std::fabs(b_[keep - 1]) <= 1e-17 * largest) --keep;
    a_.resize(keep);
    b_.resize(keep);
    if (std::fabs(nyquist_) <= 1e-17 * largest) nyquist_ = 0.0;
  }

  // Value, derivative and (if asked) second derivative at t.
  void Eval(double t, double* value, double* slope, double* curvature = nullptr) const {
    const std::complex<double> step(std::cos(omega_ * t), std::sin(omega_ * t));
    std::complex<double> e = step;
    double v = a0_;
    double d = 0.0;
    double dd = 0.0;
    for (std::size_t k = 1; k <= a_.size(); ++k) {
      const double kw = k * omega_;
      const double x = a_[k - 1] * e.real() + b_[k - 1] * e.imag();
      v += x;
      d += kw * (b_[k - 1] * e.real() - a_[k - 1] * e.imag());
      dd -= kw * kw * x;
      e *= step;
    }
    if (nyquist_ != 0.0) {
      const double kw = half_ * omega_;
      v += nyquist_ * std::cos(kw * t);
      d -= kw * nyquist_ * std::sin(kw * t);
      dd -= kw * kw * nyquist_ * std::cos(kw * t);
    }
    *value = v;
    *slope = d;
    if (curvature) *curvature = dd;
  }

  // An antiderivative: F(t + T) = F(t) + A_0 T.
  double Antiderivative(double t) const {
    const std::complex<double> step(std::cos(omega_ * t), std::sin(omega_ * t));
    std::complex<double> e = step;
    double F = a0_ * t;
    for (std::size_t k = 1; k <= a_.size(); ++k) {
      const double kw = k * omega_;
      F += (a_[k - 1] * e.imag() - b_[k - 1] * e.real()) / kw;
      e *= step;
    }
    if (nyquist_ != 0.0) {
      const double kw = half_ * omega_;
      F += nyquist_ * std::sin(kw * t) / kw;
    }
    return F;
  }

  double mean() const { return a0_; }
  std::size_t harmonics() const { return a_.size(); }
  double period() const { return period_; }

  // The zero of the interpolant in [lo, hi], whose ends have opposite signs (f_lo and f_hi are
  // the values there): Newton from the secant point, kept inside a shrinking bracket.
  double Root(double lo, double hi, double f_lo, double f_hi) const {
    double t = (f_lo != f_hi) ? lo + (hi - lo) * f_lo / (f_lo - f_hi) : 0.5 * (lo + hi);
    if (!(t > lo && t < hi)) t = 0.5 * (lo + hi);
    const bool lo_positive = f_lo > 0.0;
    for (int it = 0; it < 40; ++it) {
      double v, d;
      Eval(t, &v, &d);
      if (v == 0.0) return t;
      if ((v > 0.0) == lo_positive) {
        lo = t;
      } else {
        hi = t;
      }
      const double step = (d != 0.0) ? v / d : kInfinity;
      // Newton converges quadratically: a step this small leaves an error near 1e-18 T.
      if (std::fabs(step) <= 1e-9 * period_) return std::clamp(t - step, lo, hi);
      double next = t - step;
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      t = next;
      if (hi - lo <= 1e-14 * period_) break;
    }
    return t;
  }

  // The extremum of the interpolant near t0 inside [lo, hi]: Newton on the derivative.
  double Extremum(double t0, double lo, double hi) const {
    double t = t0;
    for (int it = 0; it < 20; ++it) {
      double v, d, dd;
      Eval(t, &v, &d, &dd);
      if (dd == 0.0) break;
      double next = t - d / dd;
      if (!(next >= lo && next <= hi)) next = std::clamp(next, lo, hi);
      const double moved = std::fabs(next - t);
      t = next;
      if (moved <= 1e-14 * period_) break;
    }
    return t;
  }

 private:
  double period_;
  double omega_;
  double a0_;
  std::vector<double> a_, b_;
  double nyquist_;
  int half_;
};

}  // namespace

namespace {

struct Crossing {
  double t;
  bool rising;
};

// The sign changes of the trigonometric interpolant of x, sorted in [0, T).
std::vector<Crossing> FindCrossings(const Eigen::VectorXd& x, double period,
                                    const TrigInterpolant& interp) {
  const int M = static_cast<int>(x.size());
  const double h = period / M;
  // Crossings of the interpolant located from the sign changes of the samples, plus pairs
  // hidden between two samples of one sign near a tangency.
  std::vector<Crossing> crossings;
  auto add = [&](double t, bool rising) {
    t = std::fmod(t, period);
    if (t < 0.0) t += period;
    crossings.push_back({t, rising});
  };
  for (int m = 0; m < M; ++m) {
    const int prev = (m + M - 1) % M;
    const int next = (m + 1) % M;
    const bool pos_here = x(m) > 0.0;
    const double lo = m * h;
    if (pos_here != (x(next) > 0.0)) {
      add(interp.Root(lo, lo + h, x(m), x(next)), !pos_here);
      continue;
    }
    // Near-tangency: a sample that is a local extremum of one sign may hide two crossings of
    // the interpolant between its neighbours. Where the parabola through the three samples
    // comes within half of x(m) of zero, look at the interpolant's extremum and, if it
    // crosses, add both zeros.
    if ((x(prev) > 0.0) != pos_here) continue;
    const double curv = x(next) - 2.0 * x(m) + x(prev);
    const double slope = 0.5 * (x(next) - x(prev));
    const bool extremum =
        pos_here ? (x(m) <= x(prev) && x(m) <= x(next)) : (x(m) >= x(prev) && x(m) >= x(next));
    if (!extremum || curv == 0.0) continue;
    const double vertex = x(m) - slope * slope / (2.0 * curv);
    if (std::fabs(vertex) > 0.5 * std::fabs(x(m)) && (vertex > 0.0) == pos_here) continue;
    const double offset = std::clamp(-slope / curv, -1.0, 1.0) * h;
    const double t_ext = interp.Extremum(lo + offset, lo - h, lo + h);
    double v_ext, d_ext;
    interp.Eval(t_ext, &v_ext, &d_ext);
    if (v_ext == 0.0 || (v_ext > 0.0) == pos_here) continue;
    add(interp.Root(lo - h, t_ext, x(prev), v_ext), !pos_here);
    add(interp.Root(t_ext, lo + h, v_ext, x(next)), pos_here);
  }
  std::sort(crossings.begin(), crossings.end(),
            [](const Crossing& p, const Crossing& q) { return p.t < q.t; });
  return crossings;
}

// ∫ g over the set where x > 0, with g's interpolant integrated exactly between crossings.
double IntegralOverPositiveSet(const std::vector<Crossing>& crossings, const TrigInterpolant& g) {
  const double period = g.period();
  // Positive stretches run from a rising crossing to the following falling one, cyclically.
  double total = 0.0;
  const std::size_t count = crossings.size();
  for (std::size_t i = 0; i < count; ++i) {
    if (!crossings[i].rising) continue;
    const std::size_t j = (i + 1) % count;
    const double end = crossings[j].t;
    const double start = crossings[i].t;
    double wrap = 0.0;
    if (end <= start) wrap = g.mean() * period;  // F(end + T) = F(end) + A_0 T
    total += g.Antiderivative(end) + wrap - g.Antiderivative(start);
  }
  return total;
}

}  // namespace

double PositiveSetIntegral(const Eigen::VectorXd& x, const Eigen::VectorXd& g, double period) {
  const int M = static_cast<int>(x.size());
  if (M == 0) return 0.0;
  bool any_pos = false;
  bool any_neg = false;
  for (int m = 0; m < M; ++m) {
    any_pos |= x(m) > 0.0;
    any_neg |= x(m) < 0.0;
  }
  if (!any_pos) return 0.0;
  const TrigInterpolant ix(x, period);
  // Each crossing costs a root search of ~10 evaluations of every kept harmonic. A signal
  // with thousands of crossings and harmonics (angles of 1e6 rad: minutes per call) is not one
  // an arm makes; its integral is then the grid's sum over the samples where x > 0, which is
  // what the crossings refine.
  std::size_t sign_changes = 0;
  for (int m = 0; m < M; ++m) sign_changes += (x(m) > 0.0) != (x((m + 1) % M) > 0.0);
  if (static_cast<double>(sign_changes) * static_cast<double>(ix.harmonics() + 1) >
      kMaxCrossingWork) {
    double sum = 0.0;
    for (int m = 0; m < M; ++m) sum += x(m) > 0.0 ? g(m) : 0.0;
    return (period / M) * sum;
  }
  std::vector<Crossing> crossings = FindCrossings(x, period, ix);
  if (crossings.empty()) return (period / M) * g.sum();  // smooth periodic: spectral
  if (&x == &g) return IntegralOverPositiveSet(crossings, ix);
  return IntegralOverPositiveSet(crossings, TrigInterpolant(g, period));
}

double PositivePartIntegral(const Eigen::VectorXd& x, double period) {
  return PositiveSetIntegral(x, x, period);
}

IndexSet JointIndices(const JointSignals& s, ActuatorType type, const JointActuator& actuator,
                      const SpringSetting& spring) {
  Eigen::VectorXd tau, omega;
  MotorMotion(s, type, spring, &tau, &omega);
  const Eigen::VectorXd power = tau.cwiseProduct(omega);
  IndexSet out;
  out.J1 = s.weight * power.squaredNorm();
  out.J2 = s.weight * tau.squaredNorm();
  if (actuator.motor) {
    const MotorModel& motor = *actuator.motor;
    const double eta = motor.recovery;
    double mechanical = eta * s.weight * power.sum();
    if (eta < 1.0) mechanical += (1.0 - eta) * PositivePartIntegral(power, s.period);
    out.JT = motor.copper_weight() * out.J2 + mechanical;
  } else {
    out.JT = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

double TrapezoidalJT(const JointSignals& s, ActuatorType type, const MotorModel& motor,
                     const SpringSetting& spring) {
  Eigen::VectorXd tau, omega;
  MotorMotion(s, type, spring, &tau, &omega);
  const double eta = motor.recovery;
  double sum = 0.0;
  for (int m = 0; m < s.samples(); ++m) {
    const double p = tau(m) * omega(m);
    sum += motor.copper_weight() * tau(m) * tau(m) + (p >= 0.0 ? p : eta * p);
  }
  return s.weight * sum;
}

}  // namespace springtune
