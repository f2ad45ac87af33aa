// Periodic link trajectories (physics.md §5). Everything is a Fourier series per joint,
//   q_j(t) = B_j + Σ_k (a_jk cos kΩt + b_jk sin kΩt),   Ω = 2π/T,
// whose derivatives up to order 4 are exact. Uniform samples of one period (measured on the
// robot) become such a series through the FFT, optionally truncated at a cut-off harmonic: a
// low-pass filter whose derivatives are spectral. Sampling on a uniform grid gives the
// kinematics that the dynamics and the indices work on.
#pragma once

#include <Eigen/Core>

namespace springtune {

struct FourierTrajectory {
  double period = 0.0;
  Eigen::VectorXd offset;     // B_j, one per joint
  Eigen::MatrixXd cos_coeff;  // a_jk: joints × harmonics (column k−1 is harmonic k)
  Eigen::MatrixXd sin_coeff;  // b_jk: joints × harmonics

  int dof() const { return static_cast<int>(offset.size()); }
  int harmonics() const { return static_cast<int>(cos_coeff.cols()); }
  double omega() const;
  // Throws std::invalid_argument when sizes disagree, T <= 0 or a value is not finite.
  void Validate() const;
};

// The largest harmonic that N uniform samples resolve without touching Nyquist: (N − 1) / 2.
int MaxResolvedHarmonic(int samples);

// Fourier series of uniform samples q (joints × N over [0, T)). max_harmonic < 0 keeps every
// resolved harmonic; otherwise harmonics above it are dropped (the low-pass cut-off). The
// Nyquist term of an even N is always dropped: its odd derivatives are undefined on the grid.
// Throws std::invalid_argument when N < 3, max_harmonic > MaxResolvedHarmonic(N) or T <= 0.
FourierTrajectory FourierFromSamples(double period, const Eigen::MatrixXd& q, int max_harmonic);

// q and its time derivatives up to order 4 on the uniform grid t_k = k T / M, k = 0..M−1.
struct Kinematics {
  // Row-major: each joint's samples lie side by side, as the per-joint signals and the
  // four-sample load sweep (actuation.cpp) read them.
  using Samples = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  double period = 0.0;
  Samples d[5];  // d[r] is joints × M: the r-th time derivative of q

  int dof() const { return static_cast<int>(d[0].rows()); }
  int samples() const { return static_cast<int>(d[0].cols()); }
  double time(int k) const { return period * k / samples(); }
};

Kinematics SampleKinematics(const FourierTrajectory& trajectory, int samples);

// q and its derivatives at one time (for constraints at waypoints): joints × 5.
Eigen::MatrixXd EvaluateAt(const FourierTrajectory& trajectory, double t);

}  // namespace springtune
