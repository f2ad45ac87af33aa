// Fourier trajectories: evaluation with exact derivatives, and the series of uniform samples.
//
// The FFT is Eigen's unsupported FFT module on its default kissfft backend: it ships with
// libeigen3-dev (core already depends on Eigen, so no new package), it is header-only, licensed
// MPL-2 (FFTW is GPL, which would bind every lab that links springtune::core), and it handles
// any N by mixed radix, which measured trajectories need (a 5 ms sampling of a 1.4 s period is
// not a power of two). Speed is no concern: one transform of a few thousand points per task.
#include "springtune/core/trajectory.hpp"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "harmonic_derivatives.hpp"

namespace springtune {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

}  // namespace

double FourierTrajectory::omega() const { return kTwoPi / period; }

void FourierTrajectory::Validate() const {
  if (!(std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("trajectory: period must be positive and finite, got " +
                                std::to_string(period));
  }
  if (cos_coeff.rows() != offset.size() || sin_coeff.rows() != offset.size() ||
      cos_coeff.cols() != sin_coeff.cols()) {
    throw std::invalid_argument(
        "trajectory: expected offset, cos and sin for every joint with "
        "as many cos as sin coefficients");
  }
  if (!offset.allFinite() || !cos_coeff.allFinite() || !sin_coeff.allFinite()) {
    throw std::invalid_argument("trajectory: coefficients must be finite");
  }
}

int MaxResolvedHarmonic(int samples) { return samples < 1 ? 0 : (samples - 1) / 2; }

FourierTrajectory FourierFromSamples(double period, const Eigen::MatrixXd& q, int max_harmonic) {
  const int n = static_cast<int>(q.rows());
  const int N = static_cast<int>(q.cols());
  if (N < 3) {
    throw std::invalid_argument("samples: expected at least 3 samples per joint, got " +
                                std::to_string(N));
  }
  if (!(std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("samples: period must be positive and finite");
  }
  const int resolved = MaxResolvedHarmonic(N);
  if (max_harmonic > resolved) {
    throw std::invalid_argument("samples: " + std::to_string(N) +
                                " samples resolve harmonics up to " + std::to_string(resolved) +
                                ", asked for " + std::to_string(max_harmonic));
  }
  const int H = max_harmonic < 0 ? resolved : max_harmonic;
  FourierTrajectory traj;
  traj.period = period;
  traj.offset.resize(n);
  traj.cos_coeff.resize(n, H);
  traj.sin_coeff.resize(n, H);
  Eigen::FFT<double> fft;
  std::vector<double> row(N);
  std::vector<std::complex<double>> spectrum;
  for (int j = 0; j < n; ++j) {
    for (int k = 0; k < N; ++k) row[k] = q(j, k);
    fft.fwd(spectrum, row);
    // X_k = Σ x_m e^{−2πi km/N}; x(t) = X_0/N + Σ_k (2/N)(Re X_k cos kΩt − Im X_k sin kΩt).
    traj.offset(j) = spectrum[0].real() / N;
    for (int k = 1; k <= H; ++k) {
      traj.cos_coeff(j, k - 1) = 2.0 * spectrum[k].real() / N;
      traj.sin_coeff(j, k - 1) = -2.0 * spectrum[k].imag() / N;
    }
  }
  return traj;
}

Kinematics SampleKinematics(const FourierTrajectory& trajectory, int samples) {
  const int n = trajectory.dof();
  const int H = trajectory.harmonics();
  const int M = samples;
  const double w = trajectory.omega();
  Kinematics kin;
  kin.period = trajectory.period;
  for (auto& d : kin.d) d.resize(n, M);
  // cos(kΩt_m), sin(kΩt_m) from the exact values of the grid's angle (no recurrence drift):
  // the M-th roots of unity, computed once per grid size and thread (a stiffness solve samples
  // the same grid again and again; the libm calls were a fifth of its time, bench_stiffness).
  thread_local std::vector<double> roots_cos, roots_sin;
  if (static_cast<int>(roots_cos.size()) != M) {
    roots_cos.resize(M);
    roots_sin.resize(M);
    for (int i = 0; i < M; ++i) {
      const double angle = kTwoPi * static_cast<double>(i) / M;
      roots_cos[i] = std::cos(angle);
      roots_sin[i] = std::sin(angle);
    }
  }
  // Harmonic by harmonic along each joint's rows (contiguous: the compiler vectorises the
  // first harmonic, whose roots are the table itself); restrict: the rows written alias
  // nothing read.
  for (int j = 0; j < n; ++j) {
    double* __restrict d0 = kin.d[0].row(j).data();
    double* __restrict d1 = kin.d[1].row(j).data();
    double* __restrict d2 = kin.d[2].row(j).data();
    double* __restrict d3 = kin.d[3].row(j).data();
    double* __restrict d4 = kin.d[4].row(j).data();
    const double* __restrict cos_root = roots_cos.data();
    const double* __restrict sin_root = roots_sin.data();
    const double offset = trajectory.offset(j);
    for (int m = 0; m < M; ++m) {
      d0[m] = offset;
      d1[m] = d2[m] = d3[m] = d4[m] = 0.0;
    }
    for (int k = 1; k <= H; ++k) {
      internal::HarmonicRates rates(k * w);
      // The grid has always squared (kΩ)² here; (kΩ)³ kΩ differs in the last bit for about
      // two harmonics in five, and the examples' indices with it: kept for identical results.
      rates.w4 = rates.w2 * rates.w2;
      const double a = trajectory.cos_coeff(j, k - 1);
      const double b = trajectory.sin_coeff(j, k - 1);
      const auto add = [&](int m, double c, double s) {
        double d[5];
        internal::HarmonicDerivatives(a * c + b * s, b * c - a * s, rates, d);
        d0[m] += d[0];
        d1[m] += d[1];
        d2[m] += d[2];
        d3[m] += d[3];
        d4[m] += d[4];
      };
      const int step = k % M;
      if (step == 1) {
        for (int m = 0; m < M; ++m) add(m, cos_root[m], sin_root[m]);
        continue;
      }
      int root = 0;  // k·m mod M, stepped rather than divided
      for (int m = 0; m < M; ++m) {
        add(m, cos_root[root], sin_root[root]);
        root += step;
        if (root >= M) root -= M;
      }
    }
  }
  return kin;
}

Eigen::MatrixXd EvaluateAt(const FourierTrajectory& trajectory, double t) {
  const int n = trajectory.dof();
  const double w = trajectory.omega();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(n, 5);
  out.col(0) = trajectory.offset;
  for (int k = 1; k <= trajectory.harmonics(); ++k) {
    const double kw = k * w;
    const internal::HarmonicRates rates(kw);
    const double c = std::cos(kw * t);
    const double s = std::sin(kw * t);
    for (int j = 0; j < n; ++j) {
      const double a = trajectory.cos_coeff(j, k - 1);
      const double b = trajectory.sin_coeff(j, k - 1);
      double d[5];
      internal::HarmonicDerivatives(a * c + b * s, b * c - a * s, rates, d);
      for (int r = 0; r < 5; ++r) out(j, r) += d[r];
    }
  }
  return out;
}

}  // namespace springtune
