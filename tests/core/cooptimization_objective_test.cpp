// The co-optimisation's objective (core/src/cooptimization_objective.hpp), checked directly:
// its gradient against central differences on planar and spatial robots (every size of the
// one-pass dynamics Jacobian, and the per-joint passes beyond seven joints), for J1, J2 and
// the smoothed JT, SEA and PEA; the motor torque and speed's Jacobian (the motor limits'
// constraint rows) against central differences with the springs inside their bounds, where
// they move with the trajectory; its Gauss–Newton Hessian against the exact one where they
// must agree (a linear joint with its spring on a bound); the half-wave grid against the full
// one.
#include "cooptimization_objective.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <tuple>
#include <vector>

#include "test_arms.hpp"
#include "test_robots.hpp"

namespace springtune::internal {
namespace {

// Central differences of the objective, step h per coefficient.
Eigen::VectorXd NumericGradient(const CoOptimizationObjective& obj, const Eigen::VectorXd& x,
                                double h) {
  Eigen::VectorXd g(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd a = x, b = x;
    a(i) += h;
    b(i) -= h;
    g(i) = (obj.Evaluate(a, nullptr) - obj.Evaluate(b, nullptr)) / (2.0 * h);
  }
  return g;
}

double RelativeError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(b.cwiseAbs().maxCoeff(), 1e-300);
}

struct GradientCase {
  std::string name;
  RobotModel robot;
  double period;
};

std::vector<GradientCase> GradientCases() {
  return {{"planar 2-link horizontal", RobotModel(testing::PaperArm(Plane::kHorizontal)), 2.0},
          {"planar 3-link vertical", RobotModel(testing::ThreeLinkArm(Plane::kVertical)), 2.0},
          {"UR5-like 6-DoF", testing::Ur5Like(), 3.0},
          {"random 8-joint chain (per-joint passes)", testing::RandomChain(8, 5), 2.0}};
}

// The gradient's largest error relative to its largest entry, against central differences at a
// random trajectory of 3 harmonics on 64 samples (JT smoothed at 1 % of the power scale).
double GradientError(const GradientCase& c, const Actuation& act, CostIndex index, unsigned seed) {
  CoOptimizationObjective obj(c.robot, act, index, c.period, 3, 64);
  const Eigen::VectorXd x =
      obj.FromTrajectory(testing::RandomTrajectory(c.robot.dof(), 3, c.period, seed));
  if (index == CostIndex::kJT) obj.SetSmoothing(1e-2 * obj.PowerScale(x));
  Eigen::VectorXd g;
  obj.Evaluate(x, &g);
  return RelativeError(g, NumericGradient(obj, x, 1e-6));
}

TEST(CoOptimizationObjective, GradientMatchesCentralDifferences) {
  for (const GradientCase& c : GradientCases()) {
    const int n = c.robot.dof();
    for (CostIndex index : {CostIndex::kJ2, CostIndex::kJ1, CostIndex::kJT}) {
      // Stiffness bounds that keep the springs inside (the envelope theorem's case) and a
      // motor on every joint for JT.
      const Actuation act = testing::SeaActuation(n, 0.5, 5000.0, 0.02);
      const double error = GradientError(c, act, index, 11 + n);
      EXPECT_LT(error, 1e-6) << c.name << ", " << ToString(index);
      testing::Report("gradient_error_" + std::to_string(n) + "_" + ToString(index), error);
    }
  }
}

// PEA: the inner optimum is over (K, p), the preload too; JT is SEA only (the objective refuses
// it). The bounds keep both inside on these trajectories.
TEST(CoOptimizationObjective, PeaGradientMatchesCentralDifferences) {
  for (const GradientCase& c : GradientCases()) {
    const int n = c.robot.dof();
    if (n > 6) continue;
    for (CostIndex index : {CostIndex::kJ2, CostIndex::kJ1}) {
      const Actuation act = testing::PeaActuation(n, 0.0, 5000.0, -10.0, 10.0);
      const double error = GradientError(c, act, index, 31 + n);
      EXPECT_LT(error, 1e-6) << c.name << ", " << ToString(index);
      testing::Report("pea_gradient_error_" + std::to_string(n) + "_" + ToString(index), error);
    }
  }
}

// τ_j and ω_j at the optimal springs and their total derivatives by x, the rows Ipopt sees for
// the motor torque and speed limits. With the springs inside their bounds the optimum moves
// with the trajectory (the implicit-function term of the header); with an SEA on the planar
// arms, J1, J2 and the smoothed JT, and with a PEA (K and the preload move) for J1 and J2.
TEST(CoOptimizationObjective, MotorMotionJacobianMatchesCentralDifferences) {
  struct MotionCase {
    std::string name;
    RobotModel robot;
    Actuation act;
    double period;
  };
  const std::vector<MotionCase> cases = {
      {"SEA planar 2-link vertical", RobotModel(testing::PaperArm(Plane::kVertical)),
       testing::SeaActuation(2, 0.01, 5.0), 2.0},
      {"SEA planar 3-link vertical", RobotModel(testing::ThreeLinkArm(Plane::kVertical)),
       testing::SeaActuation(3, 1.0, 200.0, 0.05), 2.0},
      {"SEA UR5-like", testing::Ur5Like(), testing::SeaActuation(6, 0.5, 5000.0, 0.02), 3.0},
      {"PEA planar 2-link vertical", RobotModel(testing::PaperArm(Plane::kVertical)),
       testing::PeaActuation(2, 0.0, 2.0, -3.2, 3.2), 2.0},
      {"PEA planar 3-link vertical", RobotModel(testing::ThreeLinkArm(Plane::kVertical)),
       testing::PeaActuation(3, 0.0, 5000.0, -10.0, 10.0), 2.0}};
  const int M = 32;
  const double h = 1e-6;
  for (const MotionCase& c : cases) {
    const int n = c.robot.dof();
    for (CostIndex index : {CostIndex::kJ2, CostIndex::kJ1, CostIndex::kJT}) {
      if (index == CostIndex::kJT && c.act.type == ActuatorType::kPea) continue;
      CoOptimizationObjective obj(c.robot, c.act, index, c.period, 2, M);
      const Eigen::VectorXd x = obj.FromTrajectory(testing::RandomTrajectory(n, 2, c.period, 5));
      if (index == CostIndex::kJT) obj.SetSmoothing(1e-2 * obj.PowerScale(x));
      const CoOptimizationObjective::MotorMotionJacobian motion = obj.MotorMotionWithJacobian(x);
      ASSERT_EQ(motion.dtau.size(), static_cast<std::size_t>(n));
      std::vector<Eigen::MatrixXd> dtau(n, Eigen::MatrixXd(M, x.size()));
      std::vector<Eigen::MatrixXd> domega(n, Eigen::MatrixXd(M, x.size()));
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        Eigen::VectorXd a = x, b = x;
        a(i) += h;
        b(i) -= h;
        const auto plus = obj.MotorMotionWithJacobian(a), minus = obj.MotorMotionWithJacobian(b);
        for (int j = 0; j < n; ++j) {
          dtau[j].col(i) = (plus.tau[j] - minus.tau[j]) / (2.0 * h);
          domega[j].col(i) = (plus.omega[j] - minus.omega[j]) / (2.0 * h);
        }
      }
      double worst = 0.0;
      for (int j = 0; j < n; ++j) {
        for (const auto& [exact, numeric, what] :
             {std::tuple{&motion.dtau[j], &dtau[j], "torque"},
              std::tuple{&motion.domega[j], &domega[j], "speed"}}) {
          const double error = (*exact - *numeric).cwiseAbs().maxCoeff() /
                               std::max(numeric->cwiseAbs().maxCoeff(), 1e-300);
          EXPECT_LT(error, 1e-6) << c.name << ", " << ToString(index) << ", joint " << j + 1 << " "
                                 << what;
          worst = std::max(worst, error);
        }
      }
      testing::Report("motor_motion_error_" + std::to_string(n) + "_" + ToString(index), worst);
    }
  }
}

// One joint of a horizontal arm: f = (I + m c²) q̈ + d q̇ is linear in the trajectory, so with
// the spring held on its bound τ is linear in x, and J2 = ∫ τ² is exactly quadratic: its
// Gauss–Newton Hessian is its Hessian.
TEST(CoOptimizationObjective, GaussNewtonHessianIsExactWhereTheResidualsAreLinear) {
  ArmModel arm;
  arm.plane = Plane::kHorizontal;
  arm.links = {Link{0.3, 1.0, 0.15, 0.0075, 0.2}};
  const Actuation act = testing::SeaActuation(1, 50.0, 60.0, 0.05);  // K̂ on a bound
  CoOptimizationObjective obj(RobotModel(arm), act, CostIndex::kJ2, 2.0, 3, 64);
  const Eigen::VectorXd x = obj.FromTrajectory(testing::RandomTrajectory(1, 3, 2.0, 3));
  Eigen::VectorXd g;
  Eigen::MatrixXd H;
  obj.Evaluate(x, &g, nullptr, &H);
  const double h = 1e-5;
  Eigen::MatrixXd numeric(x.size(), x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    Eigen::VectorXd a = x, b = x, ga, gb;
    a(i) += h;
    b(i) -= h;
    obj.Evaluate(a, &ga);
    obj.Evaluate(b, &gb);
    numeric.col(i) = (ga - gb) / (2.0 * h);
  }
  const double error = (H - numeric).cwiseAbs().maxCoeff() / numeric.cwiseAbs().maxCoeff();
  EXPECT_LT(error, 1e-6);
  testing::Report("gauss_newton_hessian_error", error);
}

// The Gauss–Newton Hessian the Newton method steps with, on the Table III arm, the three-link
// arm and a UR5-like chain: with every spring held on a bound (K in a 1e-9-wide interval), J2's
// residuals are √w τ_j(x), and the model must be 2 w Σ_j ∂τ_jᵀ ∂τ_j with ∂τ_j by central
// differences of the motor torque (which checks the motor-motion Jacobian too).
TEST(CoOptimizationObjective, GaussNewtonHessianIsTwiceTheResidualGramian) {
  for (const GradientCase& c : GradientCases()) {
    const int n = c.robot.dof();
    if (n > 6) continue;
    const Actuation act = testing::SeaActuation(n, 40.0, 40.0 * (1.0 + 1e-9), 0.02);
    const int M = 32;
    CoOptimizationObjective obj(c.robot, act, CostIndex::kJ2, c.period, 2, M);
    const Eigen::VectorXd x = obj.FromTrajectory(testing::RandomTrajectory(n, 2, c.period, 7 + n));
    Eigen::VectorXd g;
    Eigen::MatrixXd H;
    obj.Evaluate(x, &g, nullptr, &H);
    const CoOptimizationObjective::MotorMotionJacobian motion = obj.MotorMotionWithJacobian(x);
    const double h = 1e-6;
    Eigen::MatrixXd numeric = Eigen::MatrixXd::Zero(x.size(), x.size());
    double jacobian_error = 0.0;
    for (int j = 0; j < n; ++j) {
      Eigen::MatrixXd dtau(M, x.size());
      for (Eigen::Index i = 0; i < x.size(); ++i) {
        Eigen::VectorXd a = x, b = x;
        a(i) += h;
        b(i) -= h;
        dtau.col(i) =
            (obj.MotorMotionWithJacobian(a).tau[j] - obj.MotorMotionWithJacobian(b).tau[j]) /
            (2.0 * h);
      }
      jacobian_error = std::max(jacobian_error, (motion.dtau[j] - dtau).cwiseAbs().maxCoeff() /
                                                    dtau.cwiseAbs().maxCoeff());
      numeric += 2.0 * (c.period / M) * dtau.transpose() * dtau;
    }
    const double error = (H - numeric).cwiseAbs().maxCoeff() / numeric.cwiseAbs().maxCoeff();
    EXPECT_LT(jacobian_error, 1e-6) << c.name;
    EXPECT_LT(error, 1e-6) << c.name;
    testing::Report("gauss_newton_gramian_error_" + std::to_string(n), error);
  }
}

// A half-wave symmetric trajectory of a horizontal arm about c2 = 0: the objective and its
// gradient on the first half of the grid equal those on the whole grid.
TEST(CoOptimizationObjective, HalfWaveGridEqualsTheFullGridOnSymmetricTrajectories) {
  const RobotModel robot(testing::PaperArm(Plane::kHorizontal));
  for (CostIndex index : {CostIndex::kJ2, CostIndex::kJ1, CostIndex::kJT}) {
    const Actuation act = testing::SeaActuation(2, 1e-3, 10.0, 0.01);
    CoOptimizationObjective full(robot, act, index, 2.0, 5, 64);
    CoOptimizationObjective half(robot, act, index, 2.0, 5, 64, true);
    EXPECT_EQ(half.samples(), 32);
    FourierTrajectory t = testing::RandomTrajectory(2, 5, 2.0, 21);
    t.offset(1) = 0.0;                // c = (offset 1, 0): the arm's symmetry
    for (int k = 1; k < 5; k += 2) {  // no even harmonic (columns 1, 3 are harmonics 2, 4)
      t.cos_coeff.col(k).setZero();
      t.sin_coeff.col(k).setZero();
    }
    const Eigen::VectorXd x = full.FromTrajectory(t);
    const double eps = 1e-2 * full.PowerScale(x);
    full.SetSmoothing(eps);
    half.SetSmoothing(eps);
    Eigen::VectorXd g_full, g_half;
    const double f_full = full.Evaluate(x, &g_full);
    const double f_half = half.Evaluate(x, &g_half);
    EXPECT_NEAR(f_half, f_full, 1e-12 * std::fabs(f_full)) << ToString(index);
    EXPECT_NEAR(half.ExactValue(x), full.ExactValue(x), 1e-9 * std::fabs(f_full))
        << ToString(index);
    // The gradient agrees in the symmetric directions (odd harmonics); the even ones and the
    // offset are held by the optimiser's equalities.
    const int P = full.coefficients_per_joint();
    for (int j = 0; j < 2; ++j) {
      for (int k = 1; k <= 5; k += 2) {
        for (int c : {j * P + k, j * P + 5 + k}) {
          EXPECT_NEAR(g_half(c), g_full(c), 1e-9 * g_full.cwiseAbs().maxCoeff())
              << ToString(index) << " coefficient " << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace springtune::internal
