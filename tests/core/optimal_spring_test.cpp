// The optimal spring of one joint: closed forms of physics.md §4 against brute force, every
// optimum against a dense grid over its bounds, exactness at the bounds, and the JT sweep on
// adversarial (many local minima) cases.
#include "springtune/core/optimal_spring.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "springtune/core/indices.hpp"
#include "test_arms.hpp"

namespace springtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The single joint of physics.md §4: inertia Mi, damping c, q = A sin ωt.
JointSignals SingleJoint(double Mi, double c, double Jm, double A, double w, int M = 64) {
  ArmModel arm;
  arm.links = {Link{0.1, 0.0, 0.0, Mi, c}};
  FourierTrajectory t;
  t.period = 2 * kPi / w;
  t.offset = Eigen::VectorXd::Zero(1);
  t.cos_coeff = Eigen::MatrixXd::Zero(1, 1);
  t.sin_coeff = Eigen::MatrixXd::Constant(1, 1, A);
  return ComputeJointSignals(arm, testing::SeaActuation(1, 1e-3, kInfinity, Jm), t, M)[0];
}

TEST(SeaJ2, SingleJointClosedForm) {
  const double A = kPi / 3, Mi = 0.1, Jm = 0.01;
  for (double c : {0.0, 0.25, 1.0}) {
    for (double w : {1.0, 4.0, 10.0}) {
      const JointSignals s = SingleJoint(Mi, c, Jm, A, w);
      JointActuator a;
      a.motor_inertia = Jm;
      a.k_min = 1e-4;
      const SpringOptimum o = OptimalSpring(s, ActuatorType::kSea, a, CostIndex::kJ2);
      const double K = Jm * w * w * (Mi * Mi * w * w + c * c) / ((Jm + Mi) * Mi * w * w + c * c);
      EXPECT_NEAR(o.spring.stiffness, K, 1e-10 * K) << "c " << c << " w " << w;
      if (c == 0.0) {
        // Resonance: the spring carries the load, the motor needs no torque at all.
        EXPECT_NEAR(o.value, 0.0, 1e-12 * JointIndices(s, ActuatorType::kSea, a, {}).J2);
        EXPECT_NEAR(JointIndices(s, ActuatorType::kSea, a, o.spring).J2, 0.0, 1e-20);
      }
    }
  }
}

TEST(SeaJ2, OptimumOutsideBoundsSitsExactlyOnTheBound) {
  const JointSignals s = SingleJoint(0.1, 0.25, 0.01, kPi / 3, 4.0);  // K̂ ≈ 0.1437
  JointActuator a;
  a.motor_inertia = 0.01;
  a.k_min = 0.2;
  a.k_max = 0.5;
  EXPECT_EQ(OptimalSpring(s, ActuatorType::kSea, a, CostIndex::kJ2).spring.stiffness, 0.2);
  a.k_min = 0.01;
  a.k_max = 0.1;
  EXPECT_EQ(OptimalSpring(s, ActuatorType::kSea, a, CostIndex::kJ2).spring.stiffness, 0.1);
}

TEST(SeaJT, RecoveryOneGivesTheJ2Optimum) {
  // η = 1: ∫τω does not depend on K, so argmin JT = argmin J2 (physics.md §4).
  const ArmModel arm = testing::PaperArm();
  Actuation act = testing::SeaActuation(2, 0.01, 5.0);
  for (JointActuator& a : act.joints) a.motor->recovery = 1.0;
  for (unsigned seed : {1u, 2u, 3u}) {
    const FourierTrajectory traj = testing::RandomTrajectory(2, 3, 1.4, seed);
    const auto signals = ComputeJointSignals(arm, act, traj, 512);
    for (int j = 0; j < 2; ++j) {
      const double kj2 =
          OptimalSpring(signals[j], ActuatorType::kSea, act.joints[j], CostIndex::kJ2)
              .spring.stiffness;
      const double kjt =
          OptimalSpring(signals[j], ActuatorType::kSea, act.joints[j], CostIndex::kJT)
              .spring.stiffness;
      EXPECT_NEAR(kjt, kj2, 1e-6 * kj2) << "seed " << seed << " joint " << j;
    }
  }
}

// The index the optimiser minimises, on the same grid (JT unpolished: the trapezoidal rule).
double Objective(const JointSignals& s, ActuatorType type, const JointActuator& a, CostIndex index,
                 const SpringSetting& spring) {
  if (index == CostIndex::kJT) return TrapezoidalJT(s, type, *a.motor, spring);
  Eigen::VectorXd tau, omega;
  MotorMotion(s, type, spring, &tau, &omega);
  return index == CostIndex::kJ2 ? s.weight * tau.squaredNorm()
                                 : s.weight * tau.cwiseProduct(omega).squaredNorm();
}

struct GridCase {
  ActuatorType type;
  CostIndex index;
  bool bounded;
};

class DenseGrid : public ::testing::TestWithParam<GridCase> {};

TEST_P(DenseGrid, OptimumIsNoWorseThanAnyGridPoint) {
  const GridCase p = GetParam();
  const ArmModel arm = testing::PaperArm(Plane::kVertical);
  Actuation act = p.type == ActuatorType::kSea
                      ? testing::SeaActuation(2, 0.02, p.bounded ? 0.3 : kInfinity)
                      : testing::PeaActuation(2, 0.0, p.bounded ? 0.4 : kInfinity, -0.5, 0.5);
  for (unsigned seed : {4u, 5u}) {
    const FourierTrajectory traj = testing::RandomTrajectory(2, 3, 1.1, seed);
    const auto signals = ComputeJointSignals(arm, act, traj, 256);
    for (int j = 0; j < 2; ++j) {
      const JointActuator& a = act.joints[j];
      const SpringOptimum o = OptimalSpring(signals[j], p.type, a, p.index, false);
      const double best = Objective(signals[j], p.type, a, p.index, o.spring);
      ASSERT_GE(o.spring.stiffness, a.k_min);
      ASSERT_LE(o.spring.stiffness, a.k_max);
      if (p.type == ActuatorType::kPea) {
        ASSERT_GE(o.spring.preload, a.preload_min - 1e-12);
        ASSERT_LE(o.spring.preload, a.preload_max + 1e-12);
      }
      // Grid over the bounds (an unbounded K_max: up to 1e4 and the rigid limit).
      const double k_hi = std::isfinite(a.k_max) ? a.k_max : 1e4;
      const double k_lo = a.k_min > 0 ? a.k_min : 1e-6;
      std::vector<SpringSetting> grid;
      const int nk = 2000;
      for (int i = 0; i <= nk; ++i) {
        const double K = k_lo * std::pow(k_hi / k_lo, double(i) / nk);
        if (p.type == ActuatorType::kSea) {
          grid.push_back({K, 0.0});
        } else {
          for (int e = 0; e <= 40; ++e) {
            grid.push_back({K, a.preload_min + (a.preload_max - a.preload_min) * e / 40.0});
          }
        }
      }
      grid.push_back(SpringSetting{p.type == ActuatorType::kSea ? kInfinity : 0.0, 0.0});
      if (p.type == ActuatorType::kPea && a.k_min == 0.0) grid.push_back({0.0, 0.0});
      double grid_best = kInfinity;
      for (const SpringSetting& g : grid) {
        if (!std::isfinite(a.k_max) || g.stiffness <= a.k_max) {
          grid_best = std::min(grid_best, Objective(signals[j], p.type, a, p.index, g));
        }
      }
      EXPECT_LE(best, grid_best * (1 + 1e-12) + 1e-300)
          << ToString(p.type) << " " << ToString(p.index) << " joint " << j << " K "
          << o.spring.stiffness;
      // The reported value is the objective at the reported spring.
      EXPECT_NEAR(o.value, best, 1e-9 * std::fabs(best) + 1e-300);
      if (p.index == CostIndex::kJT) {
        // Polished on the accurate integral: no worse than the accurate JT anywhere on a grid.
        const SpringOptimum polished = OptimalSpring(signals[j], p.type, a, p.index);
        EXPECT_NEAR(polished.value, JointIndices(signals[j], p.type, a, polished.spring).JT,
                    1e-12 * polished.value);
        double accurate_grid = kInfinity;
        for (std::size_t g = 0; g < grid.size(); g += 7) {
          if (std::isfinite(a.k_max) && grid[g].stiffness > a.k_max) continue;
          accurate_grid = std::min(accurate_grid, JointIndices(signals[j], p.type, a, grid[g]).JT);
        }
        EXPECT_LE(polished.value, accurate_grid * (1 + 1e-9));
        EXPECT_LE(polished.value, JointIndices(signals[j], p.type, a, o.spring).JT * (1 + 1e-12));
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllKinds, DenseGrid,
                         ::testing::Values(GridCase{ActuatorType::kSea, CostIndex::kJ1, true},
                                           GridCase{ActuatorType::kSea, CostIndex::kJ1, false},
                                           GridCase{ActuatorType::kSea, CostIndex::kJ2, true},
                                           GridCase{ActuatorType::kSea, CostIndex::kJ2, false},
                                           GridCase{ActuatorType::kSea, CostIndex::kJT, true},
                                           GridCase{ActuatorType::kSea, CostIndex::kJT, false},
                                           GridCase{ActuatorType::kPea, CostIndex::kJ1, true},
                                           GridCase{ActuatorType::kPea, CostIndex::kJ1, false},
                                           GridCase{ActuatorType::kPea, CostIndex::kJ2, true},
                                           GridCase{ActuatorType::kPea, CostIndex::kJ2, false},
                                           GridCase{ActuatorType::kPea, CostIndex::kJT, true},
                                           GridCase{ActuatorType::kPea, CostIndex::kJT, false}));

// Synthetic signals whose JT(u) has many local minima: few samples with large, random
// coefficients make a piecewise quadratic with kinks everywhere.
JointSignals Adversarial(unsigned seed, int M) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  JointSignals s;
  s.period = 1.0;
  s.weight = 1.0 / M;
  s.q = s.dq = s.ddq = s.f = s.df = s.ddf = s.a = s.b = Eigen::VectorXd(M);
  for (int m = 0; m < M; ++m) {
    s.a(m) = u(rng);
    s.b(m) = 3.0 * u(rng);
    s.dq(m) = u(rng);
    s.df(m) = 3.0 * u(rng);
    s.q(m) = u(rng);
  }
  return s;
}

TEST(SeaJT, AdversarialManyLocalMinimaFindsTheGlobalOne) {
  JointActuator a;
  a.k_min = 0.2;
  a.k_max = 50.0;
  a.motor = MotorModel{1e-3, 1.0, 1.0, 0.0};
  int cases_with_several_minima = 0;
  for (unsigned seed = 0; seed < 40; ++seed) {
    const JointSignals s = Adversarial(seed, 6);
    const SpringOptimum o = OptimalSpring(s, ActuatorType::kSea, a, CostIndex::kJT, false);
    // Dense grid in u = 1/K, and a count of its local minima.
    const int N = 200000;
    double grid_best = kInfinity;
    int minima = 0;
    double prev2 = kInfinity, prev1 = kInfinity;
    for (int i = 0; i <= N; ++i) {
      const double uu = 1.0 / a.k_max + (1.0 / a.k_min - 1.0 / a.k_max) * i / N;
      const double v = TrapezoidalJT(s, ActuatorType::kSea, *a.motor, {1.0 / uu, 0.0});
      grid_best = std::min(grid_best, v);
      if (prev1 < prev2 && prev1 < v) ++minima;
      prev2 = prev1;
      prev1 = v;
    }
    if (minima >= 2) ++cases_with_several_minima;
    EXPECT_LE(o.value, grid_best + 1e-12 * std::fabs(grid_best)) << "seed " << seed;
  }
  // The cases are adversarial indeed: a local search from one start could stop short.
  EXPECT_GE(cases_with_several_minima, 3) << cases_with_several_minima;
}

TEST(RealCubicRoots, FindsAllRealRoots) {
  double r[3];
  ASSERT_EQ(RealCubicRoots(1, -6, 11, -6, r), 3);  // (x−1)(x−2)(x−3)
  std::sort(r, r + 3);
  EXPECT_NEAR(r[0], 1, 1e-12);
  EXPECT_NEAR(r[1], 2, 1e-12);
  EXPECT_NEAR(r[2], 3, 1e-12);
  ASSERT_EQ(RealCubicRoots(0, 1, -3, 2, r), 2);  // a quadratic
  ASSERT_EQ(RealCubicRoots(0, 0, 2, -1, r), 1);
  EXPECT_NEAR(r[0], 0.5, 1e-15);
  ASSERT_EQ(RealCubicRoots(1, 0, 1, 0, r), 1);  // x (x² + 1)
  EXPECT_NEAR(r[0], 0.0, 1e-12);
  // Nearly a quadratic: roots 1 + 1e-9, 2 − 8e-9 (to first order) and about −1e9.
  ASSERT_EQ(RealCubicRoots(1e-9, 1, -3, 2, r), 3);
  std::sort(r, r + 3);
  EXPECT_NEAR(r[1], 1 + 1e-9, 1e-15);
  EXPECT_NEAR(r[2], 2 - 8e-9, 1e-15);
  EXPECT_LT(r[0], -0.99e9);
}

}  // namespace
}  // namespace springtune
