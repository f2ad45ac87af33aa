// The indices of physics.md §3: analytic values, the spectral positive-part integral, and the
// convergence of every reported index to 1e-9 relative with the automatic sample count.
#include "springtune/core/indices.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "springtune/core/stiffness_solver.hpp"
#include "test_arms.hpp"

namespace springtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(PositivePartIntegral, MatchesClosedForms) {
  for (int M : {16, 64, 255}) {
    Eigen::VectorXd x(M);
    for (int m = 0; m < M; ++m) x(m) = std::sin(2 * kPi * m / M);
    EXPECT_NEAR(PositivePartIntegral(x, 2 * kPi), 2.0, 1e-13) << M;
  }
  // ∫ max(cos t − c, 0) over one period = 2 (sin a − c a), a = acos c.
  const double c = 0.3;
  const double exact = 2.0 * (std::sin(std::acos(c)) - c * std::acos(c));
  Eigen::VectorXd x(32);
  for (int m = 0; m < 32; ++m) x(m) = std::cos(2 * kPi * m / 32) - c;
  EXPECT_NEAR(PositivePartIntegral(x, 2 * kPi), exact, 1e-13);
  // A smooth but non-trigonometric integrand converges exponentially: compare 128 with 1024.
  auto value = [](int M) {
    Eigen::VectorXd y(M);
    for (int m = 0; m < M; ++m) {
      const double t = 2 * kPi * m / M;
      y(m) = std::exp(std::sin(t)) * std::cos(2 * t) - 0.2;
    }
    return PositivePartIntegral(y, 2 * kPi);
  };
  EXPECT_NEAR(value(128), value(1024), 1e-12);
}

// Issue 18: a signal of thousands of crossings and harmonics (a power with angles of 1e6 rad)
// took a root search per crossing over every harmonic: minutes per solve. Past a work bound
// the integral is the grid's sum over the positive samples, which such a signal is resolved
// to anyway.
TEST(PositiveSetIntegral, ABroadbandSignalIsBoundedInWorkAndIsTheGridSum) {
  const int M = 65536;
  Eigen::VectorXd x(M);
  for (int m = 0; m < M; ++m) x(m) = std::sin(3000.0 * std::cos(2 * kPi * m / M) + 0.1 * m);
  double grid = 0.0;
  for (int m = 0; m < M; ++m) grid += std::max(x(m), 0.0);
  grid *= 2 * kPi / M;
  const auto t0 = std::chrono::steady_clock::now();
  const double value = PositivePartIntegral(x, 2 * kPi);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NEAR(value, grid, 1e-9 * grid);
  EXPECT_LT(seconds, 0.2);  // main: seconds (a root search at each of ~30,000 crossings)
}

TEST(JointIndices, RigidSingleJointMatchesAnalyticIntegrals) {
  // q = A sin ωt on inertia M with damping c and rotor Jm: τ = −(Jm + M) A ω² sin + c A ω cos,
  // ∫τ² = (T/2) A² [((Jm + M) ω²)² + (c ω)²].
  const double A = kPi / 3, w = 4.0, Mi = 0.1, c = 0.25, Jm = 0.01;
  ArmModel arm;
  arm.links = {Link{0.1, 0.0, 0.0, Mi, c}};
  Actuation act = testing::SeaActuation(1, 0.01, kInfinity, Jm);
  FourierTrajectory t;
  t.period = 2 * kPi / w;
  t.offset = Eigen::VectorXd::Zero(1);
  t.cos_coeff = Eigen::MatrixXd::Zero(1, 1);
  t.sin_coeff = Eigen::MatrixXd::Constant(1, 1, A);
  const auto signals = ComputeJointSignals(arm, act, t, 64);
  const IndexSet rigid = JointIndices(signals[0], ActuatorType::kSea, act.joints[0], {});
  const double T = t.period;
  const double a = (Jm + Mi) * w * w, b = c * w;
  EXPECT_NEAR(rigid.J2, 0.5 * T * A * A * (a * a + b * b), 1e-12);
  // τ ω with ω = A w cos: power = A² w (−a sin cos + b cos²); ∫(power²) in closed form.
  const double k = A * A * w;
  const double J1 = k * k * T * (a * a / 8 + 3 * b * b / 8);
  EXPECT_NEAR(rigid.J1, J1, 1e-10 * J1);
  // η = 0: JT = γ/N² J2 + ∫max(P, 0); ∫P = k T b / 2 and ∫|P| by the positive-part rule.
  const double mech = rigid.JT - act.joints[0].motor->copper_weight() * rigid.J2;
  EXPECT_GT(mech, 0.5 * k * T * b / 2);
}

TEST(IndexConvergence, AutomaticSampleCountConvergesTo1e9Relative) {
  // Every index of every configuration (optimal, rigid, K_min, K_max) at the automatic sample
  // count agrees with a grid four times finer to 1e-9 relative, for J1, J2 and JT (η = 0 and
  // 0.5), SEA and PEA.
  const ArmModel arm = testing::PaperArm(Plane::kVertical);
  const FourierTrajectory traj = testing::TableIITrajectory();
  for (ActuatorType type : {ActuatorType::kSea, ActuatorType::kPea}) {
    Actuation act = type == ActuatorType::kSea ? testing::SeaActuation(2, 0.05, 0.82)
                                               : testing::PeaActuation(2, 0.0, 2.0, -3.2, 3.2);
    for (double eta : {0.0, 0.5}) {
      for (JointActuator& a : act.joints) a.motor->recovery = eta;
      for (CostIndex index : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
        StiffnessOptions opt;
        opt.sweep_points = 0;
        const StiffnessSolution coarse = SolveStiffness(arm, act, index, traj, opt);
        ASSERT_TRUE(coarse.converged);
        EXPECT_LE(coarse.relative_change, 1e-10);
        const StiffnessSolution fine =
            SolveStiffnessAt(arm, act, index, traj, 4 * coarse.integration_samples, 0);
        for (std::size_t e = 0; e < 4; ++e) {
          for (CostIndex i : {CostIndex::kJ1, CostIndex::kJ2, CostIndex::kJT}) {
            const double x = coarse.comparison[e].total.Get(i);
            const double y = fine.comparison[e].total.Get(i);
            EXPECT_NEAR(x, y, 1e-9 * std::fabs(y))
                << ToString(type) << " " << ToString(index) << " eta " << eta << " entry "
                << coarse.comparison[e].label << " index " << ToString(i) << " M "
                << coarse.integration_samples;
          }
        }
      }
    }
  }
}

}  // namespace
}  // namespace springtune
