// The stiffness-only problem end to end: the paper's Table II case, the comparison and the
// J(K) sweep, the same trajectory as Fourier series and as samples, and a PEA whose preload
// carries gravity.
#include "springtune/core/stiffness_solver.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "springtune/core/indices.hpp"
#include "test_arms.hpp"

namespace springtune {
namespace {

const ComparisonEntry& Entry(const StiffnessSolution& s, const std::string& label) {
  for (const ComparisonEntry& e : s.comparison)
    if (e.label == label) return e;
  throw std::runtime_error("no entry " + label);
}

TEST(SolveStiffness, TableIIOptimumBeatsEveryOtherConfiguration) {
  const ArmModel arm = testing::PaperArm();
  Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  for (JointActuator& a : act.joints) a.catalogue = {0.05, 0.08, 0.1, 0.22, 0.35, 0.57, 0.82};
  for (CostIndex index : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
    const StiffnessSolution sol = SolveStiffness(arm, act, index, testing::TableIITrajectory());
    ASSERT_EQ(sol.comparison.size(), 5u);
    const double best = sol.indices.Get(index);
    for (const char* label : {"rigid", "stiffness_min", "stiffness_max", "catalogue"}) {
      EXPECT_LE(best, Entry(sol, label).total.Get(index) * (1 + 1e-12)) << label;
    }
    EXPECT_GE(sol.savings_vs_rigid, 0.0);
    EXPECT_LT(sol.savings_vs_rigid, 1.0);
    for (int j = 0; j < 2; ++j) {
      EXPECT_GE(sol.springs[j].stiffness, 0.05);
      EXPECT_LE(sol.springs[j].stiffness, 0.82);
      // The catalogue entry uses springs the lab owns.
      const double k = Entry(sol, "catalogue").springs[j].stiffness;
      EXPECT_NE(std::find(act.joints[j].catalogue.begin(), act.joints[j].catalogue.end(), k),
                act.joints[j].catalogue.end());
      // The J(K) sweep spans the bounds and never dips below the optimum.
      const StiffnessSweep& sw = sol.sweeps[j];
      ASSERT_EQ(sw.stiffness.size(), 64u);
      EXPECT_DOUBLE_EQ(sw.stiffness.front(), 0.05);
      EXPECT_DOUBLE_EQ(sw.stiffness.back(), 0.82);
      for (const IndexSet& v : sw.values) {
        EXPECT_GE(v.Get(index), sol.per_joint[j].Get(index) * (1 - 1e-9));
      }
    }
  }
}

TEST(SolveStiffness, FourierAndSamplesGiveTheSameAnswer) {
  const ArmModel arm = testing::PaperArm(Plane::kVertical);
  const FourierTrajectory fourier = testing::RandomTrajectory(2, 3, 1.3, 9);
  const Kinematics kin = SampleKinematics(fourier, 50);
  const FourierTrajectory samples = FourierFromSamples(fourier.period, kin.d[0], 3);
  for (ActuatorType type : {ActuatorType::kSea, ActuatorType::kPea}) {
    const Actuation act = type == ActuatorType::kSea
                              ? testing::SeaActuation(2, 0.05, 0.82)
                              : testing::PeaActuation(2, 0.0, 1.0, -2.0, 2.0);
    for (CostIndex index : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
      const StiffnessSolution a = SolveStiffness(arm, act, index, fourier);
      const StiffnessSolution b = SolveStiffness(arm, act, index, samples);
      for (int j = 0; j < 2; ++j) {
        EXPECT_NEAR(a.springs[j].stiffness, b.springs[j].stiffness,
                    1e-9 * a.springs[j].stiffness + 1e-15);
        EXPECT_NEAR(a.springs[j].preload, b.springs[j].preload, 1e-9);
      }
      for (CostIndex i : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
        EXPECT_NEAR(a.indices.Get(i), b.indices.Get(i), 1e-9 * a.indices.Get(i));
      }
    }
  }
}

TEST(SolveStiffness, PeaPreloadCarriesGravity) {
  // A vertical arm held near horizontal: the parallel spring's preload takes the weight, so
  // J2 falls far below the rigid arm's.
  const ArmModel arm = testing::PaperArm(Plane::kVertical);
  const Actuation act = testing::PeaActuation(2, 0.0, 2.0, -3.2, 3.2);
  FourierTrajectory t;
  t.period = 2 * 3.14159265358979323846;
  t.offset = Eigen::Vector2d(0.2, 0.1);
  t.cos_coeff = Eigen::MatrixXd(2, 1);
  t.cos_coeff << 0.1, 0.1;
  t.sin_coeff = Eigen::MatrixXd::Zero(2, 1);
  const StiffnessSolution sol = SolveStiffness(arm, act, CostIndex::kJ2, t);
  EXPECT_GT(sol.savings_vs_rigid, 0.9);
  // Mean torque of joint 1 is about (m1 c1 + m2 l1) g cos q1: the spring at its mean position
  // must supply it, K (q̄ − q_e) ≈ −τ̄.
  const double mean_load =
      (0.2 * 0.05 + 0.2 * 0.1) * 9.81 * std::cos(0.2) + 0.2 * 0.05 * 9.81 * std::cos(0.3);
  const SpringSetting& s = sol.springs[0];
  EXPECT_NEAR(s.stiffness * (0.2 - s.preload), -mean_load, 0.1 * mean_load);
}

// Issue 18: a trajectory whose integrals never converge (hundreds of rad) doubled its grid to
// 65,536 samples whatever it cost; with a time limit the last grid reached is the answer.
TEST(SolveStiffness, TheDoublingStopsAtItsTimeLimitWithTheLastGrid) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  FourierTrajectory t = testing::TableIITrajectory();
  t.cos_coeff << 900.0, -900.0;
  StiffnessOptions options;
  options.time_limit_s = 1e-6;
  const auto t0 = std::chrono::steady_clock::now();
  const StiffnessSolution cut = SolveStiffness(arm, act, CostIndex::kJT, t, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(cut.timed_out);
  EXPECT_FALSE(cut.converged);
  EXPECT_EQ(cut.integration_samples, options.min_integration_samples);
  EXPECT_LT(seconds, 0.5);
  EXPECT_EQ(cut.springs.size(), 2u);
  EXPECT_TRUE(std::isfinite(cut.indices.Get(CostIndex::kJT)));
  // Without the limit the same trajectory goes on to the largest grid.
  const StiffnessSolution full = SolveStiffness(arm, act, CostIndex::kJ2, t);
  EXPECT_FALSE(full.timed_out);
  EXPECT_EQ(full.integration_samples, StiffnessOptions().max_integration_samples);
}

// Issue 18's solve fuzzer: fig3_single_joint.json without damping. The optimal spring resonates
// with the load and J2 is exactly 0 (physics.md §4), so the optimum's indices are rounding of
// the rigid arm's; judged against 1e-12 of the rigid index they never stopped changing and the
// grid doubled to 65,536 samples (1.5 s; 20 s under the fuzzer's load). They are converged on
// the first grids.
TEST(SolveStiffness, AResonantSpringConvergesAtTheRoundingOfTheRigidIndex) {
  ArmModel arm;
  arm.links = {Link{0.1, 0.0, 0.0, 0.1, 0.0}};
  Actuation act = testing::SeaActuation(1, 0.01, kInfinity);
  act.joints[0].motor = MotorModel{3.69, 0.9655, 1.0, 0.0};
  FourierTrajectory t;
  t.period = 2.0 * M_PI / 4.0;
  t.offset = Eigen::VectorXd::Zero(1);
  t.cos_coeff = Eigen::MatrixXd::Zero(1, 1);
  t.sin_coeff = Eigen::MatrixXd::Constant(1, 1, M_PI / 3.0);
  const StiffnessSolution s = SolveStiffness(arm, act, CostIndex::kJT, t);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.integration_samples, 1024);
  const IndexSet& rigid = Entry(s, "rigid").total;
  EXPECT_LE(s.indices.J2, 1e-12 * rigid.J2);
  EXPECT_LE(s.indices.JT, 1e-12 * rigid.JT);
  // K̂ = Jm ω² (resonance with M = 0.1 at ω = 4, without damping).
  EXPECT_NEAR(s.springs[0].stiffness, 0.01 * 16.0 * 0.1 / (0.01 + 0.1), 1e-9);
}

// A time limit is honoured by not starting a grid that cannot end within it: the doubling used
// to check the clock only before each grid and then evaluate the last grid again with its sweep
// (a limit of 0.2 s took 0.64 s).
TEST(SolveStiffness, TheDoublingEndsWithinItsTimeLimit) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  FourierTrajectory t = testing::TableIITrajectory();
  t.cos_coeff << 900.0, -900.0;
  StiffnessOptions options;
  options.time_limit_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  const StiffnessSolution cut = SolveStiffness(arm, act, CostIndex::kJT, t, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(cut.timed_out);
  EXPECT_GT(cut.integration_samples, options.min_integration_samples);
  EXPECT_EQ(cut.sweeps.size(), 2u);
  EXPECT_EQ(cut.sweeps[0].values.size(), static_cast<std::size_t>(options.sweep_points));
  // The prediction errs by the load's changes, not by whole grids (before: 0.53-0.62 s).
  EXPECT_LT(seconds, 1.5 * options.time_limit_s) << cut.integration_samples << " samples";
}

TEST(SampleSolution, MotorAngleAndTorqueFollowTheSpring) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  const FourierTrajectory traj = testing::TableIITrajectory();
  const std::vector<SpringSetting> springs = {{0.2, 0}, {0.09, 0}};
  const TrajectorySamples out = SampleSolution(arm, act, traj, springs, 100);
  ASSERT_EQ(out.q.cols(), 100);
  const auto signals = ComputeJointSignals(arm, act, traj, 100);
  for (int j = 0; j < 2; ++j) {
    for (int m = 0; m < 100; m += 7) {
      EXPECT_NEAR(out.theta(j, m), out.q(j, m) + signals[j].f(m) / springs[j].stiffness, 1e-12);
      EXPECT_NEAR(out.tau(j, m), signals[j].a(m) + signals[j].b(m) / springs[j].stiffness, 1e-12);
    }
  }
  EXPECT_NEAR(out.t(1), traj.period / 100, 1e-15);
}

}  // namespace
}  // namespace springtune
