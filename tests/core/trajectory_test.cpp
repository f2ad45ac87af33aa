// Fourier trajectories: exact derivatives, and the series recovered from uniform samples.
#include "springtune/core/trajectory.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_arms.hpp"

namespace springtune {
namespace {

TEST(FourierTrajectory, DerivativesOfAHarmonicAreExact) {
  FourierTrajectory t;
  t.period = 2.0;
  t.offset = Eigen::VectorXd::Constant(1, 0.3);
  t.cos_coeff = Eigen::MatrixXd(1, 3);
  t.sin_coeff = Eigen::MatrixXd(1, 3);
  t.cos_coeff << 0.0, 0.0, 0.5;  // harmonic 3 only: 0.5 cos 3Ωt + 0.2 sin 3Ωt
  t.sin_coeff << 0.0, 0.0, 0.2;
  const double w = 3.0 * t.omega();
  const Kinematics kin = SampleKinematics(t, 40);
  for (int m = 0; m < 40; ++m) {
    const double s = w * kin.time(m);
    const double x = 0.5 * std::cos(s) + 0.2 * std::sin(s);
    const double y = -0.5 * std::sin(s) + 0.2 * std::cos(s);
    EXPECT_NEAR(kin.d[0](0, m), 0.3 + x, 1e-14);
    EXPECT_NEAR(kin.d[1](0, m), w * y, 1e-12);
    EXPECT_NEAR(kin.d[2](0, m), -w * w * x, 1e-11);
    EXPECT_NEAR(kin.d[3](0, m), -w * w * w * y, 1e-10);
    EXPECT_NEAR(kin.d[4](0, m), w * w * w * w * x, 1e-9);
    const Eigen::MatrixXd at = EvaluateAt(t, kin.time(m));
    for (int r = 0; r < 5; ++r) EXPECT_NEAR(at(0, r), kin.d[r](0, m), 1e-9 * (1 + std::pow(w, r)));
  }
}

TEST(FourierFromSamples, RecoversABandLimitedSeriesExactly) {
  const FourierTrajectory ref = testing::RandomTrajectory(2, 5, 1.3, 5);
  for (int N : {11, 12, 64, 97}) {
    const Kinematics kin = SampleKinematics(ref, N);
    const FourierTrajectory back = FourierFromSamples(ref.period, kin.d[0], 5);
    EXPECT_NEAR((back.offset - ref.offset).norm(), 0.0, 1e-13) << N;
    EXPECT_NEAR((back.cos_coeff - ref.cos_coeff).norm(), 0.0, 1e-13) << N;
    EXPECT_NEAR((back.sin_coeff - ref.sin_coeff).norm(), 0.0, 1e-13) << N;
    // Keeping every resolved harmonic: the extra ones are zero.
    const FourierTrajectory all = FourierFromSamples(ref.period, kin.d[0], -1);
    EXPECT_EQ(all.harmonics(), MaxResolvedHarmonic(N));
    EXPECT_NEAR(all.cos_coeff.rightCols(all.harmonics() - 5).norm(), 0.0, 1e-13);
  }
}

TEST(FourierFromSamples, CutOffRemovesHighFrequencyNoise) {
  const FourierTrajectory ref = testing::TableIITrajectory();
  const int N = 200;
  Kinematics kin = SampleKinematics(ref, N);
  std::mt19937 rng(1);
  std::normal_distribution<double> noise(0.0, 0.01);
  Eigen::MatrixXd noisy = kin.d[0];
  for (int j = 0; j < 2; ++j)
    for (int m = 0; m < N; ++m) noisy(j, m) += noise(rng);
  const FourierTrajectory filtered = FourierFromSamples(ref.period, noisy, 2);
  // White noise of σ = 0.01 spreads over 100 harmonics: ~1.4e-3 per coefficient.
  EXPECT_NEAR(filtered.cos_coeff(0, 0), 0.45, 5e-3);
  EXPECT_NEAR(filtered.cos_coeff(1, 0), 1.5, 5e-3);
  EXPECT_NEAR(filtered.offset(0), 1.5, 5e-3);
  EXPECT_EQ(filtered.harmonics(), 2);
}

TEST(FourierFromSamples, RejectsTooFewSamplesForTheHarmonics) {
  Eigen::MatrixXd q = Eigen::MatrixXd::Zero(1, 8);
  EXPECT_THROW(FourierFromSamples(1.0, q, 4), std::invalid_argument);  // 8 samples resolve 3
  EXPECT_NO_THROW(FourierFromSamples(1.0, q, 3));
  EXPECT_THROW(FourierFromSamples(1.0, Eigen::MatrixXd::Zero(1, 2), -1), std::invalid_argument);
  EXPECT_THROW(FourierFromSamples(0.0, q, 1), std::invalid_argument);
}

}  // namespace
}  // namespace springtune
