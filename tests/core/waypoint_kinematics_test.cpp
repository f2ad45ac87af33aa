// The tip at a Cartesian waypoint in the Fourier coefficients (core/src/waypoint_kinematics.hpp),
// the co-optimisation's Cartesian equality constraints, checked directly rather than through an
// optimiser: the joint angles against the trajectory they stand for, the Jacobian against
// eighth-order central differences of the tip, and the weighted Hessian against central
// differences of the weighted Jacobian, on the planar arms (points [x, y]) and spatial chains
// ([x, y, z]). Along one coefficient q_j moves by s·b0_k with |b0_k| ≤ 1, and the tip is a
// trigonometric polynomial of degree 1 in q_j: the stencil's truncation at h = 1e-2 is nil and
// its rounding ≈ 2e-14 of the reach, hence the tolerances of 1e-12.
#include "waypoint_kinematics.hpp"

#include <gtest/gtest.h>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "central_differences.hpp"
#include "cooptimization_objective.hpp"
#include "springtune/core/kinematics.hpp"
#include "springtune/core/trajectory.hpp"
#include "test_arms.hpp"
#include "test_robots.hpp"

namespace springtune::internal {
namespace {

using testing::FirstDerivative;

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

struct Case {
  std::string name;
  RobotModel robot;
  int dims;  // of the waypoint's point
};

std::vector<Case> Cases() {
  return {{"planar 2-link", RobotModel(testing::PaperArm(Plane::kHorizontal)), 2},
          {"planar 3-link", RobotModel(testing::ThreeLinkArm(Plane::kVertical)), 2},
          {"UR5-like", testing::Ur5Like(), 3},
          {"tilted 3-link", testing::TiltedThreeLink(), 3},
          {"random 7-joint chain", testing::RandomChain(7, 82), 3}};
}

// The objective of the robot with H harmonics: the basis rows and the coefficients' layout.
CoOptimizationObjective Layout(const RobotModel& robot, int harmonics) {
  return CoOptimizationObjective(robot, testing::SeaActuation(robot.dof(), 0.5, 5000.0),
                                 CostIndex::kJ2, 2.0, harmonics, 32);
}

TEST(WaypointKinematics, JointAnglesAreTheTrajectorysAtTheBasisRowsTime) {
  for (const Case& c : Cases()) {
    const CoOptimizationObjective layout = Layout(c.robot, 3);
    const FourierTrajectory trajectory = testing::RandomTrajectory(c.robot.dof(), 3, 2.0, 5);
    const Eigen::VectorXd x = layout.FromTrajectory(trajectory);
    for (double t : {0.0, 0.37, 1.5}) {
      const Eigen::VectorXd q = JointsAtBasis(x, layout.Basis(t, 0));
      const Eigen::VectorXd expected = EvaluateAt(trajectory, t).col(0);
      EXPECT_LE(MaxAbs(q - expected), 1e-14 * (1.0 + MaxAbs(expected))) << c.name << " t " << t;
    }
  }
}

TEST(WaypointKinematics, JacobianMatchesCentralDifferencesOfTheTip) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> time(0.0, 2.0);
  double worst = 0.0;
  for (const Case& c : Cases()) {
    const CoOptimizationObjective layout = Layout(c.robot, 3);
    const Eigen::Index size = layout.num_coefficients();
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::VectorXd x = testing::Random(static_cast<int>(size), 0.6, rng);
      const Eigen::RowVectorXd b0 = layout.Basis(time(rng), 0);
      const Eigen::MatrixXd jac =
          TipJacobianInCoefficients(c.robot, JointsAtBasis(x, b0), b0, c.dims);
      ASSERT_EQ(jac.rows(), c.dims);
      ASSERT_EQ(jac.cols(), size);
      for (Eigen::Index i = 0; i < size; ++i) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(size, i);
        const Eigen::VectorXd ref = FirstDerivative<Eigen::VectorXd>(
            [&](double s) {
              return Eigen::VectorXd(
                  TipPosition(c.robot, JointsAtBasis(x + s * e, b0)).head(c.dims));
            },
            1e-2);
        const double error = MaxAbs(jac.col(i) - ref) / c.robot.reach();
        EXPECT_LE(error, 1e-12) << c.name << ", coefficient " << i;
        worst = std::max(worst, error);
      }
    }
  }
  testing::Report("max_rel_err", worst);
}

TEST(WaypointKinematics, HessianMatchesCentralDifferencesOfTheWeightedJacobian) {
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> time(0.0, 2.0);
  double worst = 0.0;
  for (const Case& c : Cases()) {
    const CoOptimizationObjective layout = Layout(c.robot, 2);
    const Eigen::Index size = layout.num_coefficients();
    for (int trial = 0; trial < 3; ++trial) {
      const Eigen::VectorXd x = testing::Random(static_cast<int>(size), 0.6, rng);
      const Eigen::RowVectorXd b0 = layout.Basis(time(rng), 0);
      Eigen::Vector3d w = testing::Random(3, 2.0, rng);
      w.tail(3 - c.dims).setZero();  // a planar point has no z multiplier
      // Added to what is there: start from a symmetric matrix and take it off again.
      const Eigen::MatrixXd base = Eigen::MatrixXd::Identity(size, size) * 3.0;
      Eigen::MatrixXd hess = base;
      AddTipHessianInCoefficients(c.robot, JointsAtBasis(x, b0), b0, w, &hess);
      hess -= base;
      EXPECT_LE(MaxAbs(hess - hess.transpose()), 1e-15 * MaxAbs(hess)) << c.name;
      // Row i of Σ_c w_c ∂²p_c/∂x∂x is ∂(wᵀ ∂p/∂x)/∂x_i.
      Eigen::MatrixXd ref(size, size);
      for (Eigen::Index i = 0; i < size; ++i) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(size, i);
        ref.row(i) = FirstDerivative<Eigen::RowVectorXd>(
            [&](double s) {
              const Eigen::VectorXd xs = x + s * e;
              return Eigen::RowVectorXd(
                  w.head(c.dims).transpose() *
                  TipJacobianInCoefficients(c.robot, JointsAtBasis(xs, b0), b0, c.dims));
            },
            1e-2);
      }
      const double error = MaxAbs(hess - ref) / MaxAbs(ref);
      EXPECT_LE(error, 1e-12) << c.name;
      worst = std::max(worst, error);
    }
  }
  testing::Report("max_rel_err", worst);
}

TEST(WaypointKinematics, SizesThatDisagreeThrowSayingWhatWasExpected) {
  const RobotModel robot(testing::PaperArm(Plane::kHorizontal));
  const Eigen::RowVectorXd b0 = Eigen::RowVectorXd::Ones(5);
  EXPECT_THROW(JointsAtBasis(Eigen::VectorXd::Zero(9), b0), std::invalid_argument);
  EXPECT_THROW(JointsAtBasis(Eigen::VectorXd::Zero(10), Eigen::RowVectorXd()),
               std::invalid_argument);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(2);
  EXPECT_THROW(TipJacobianInCoefficients(robot, q, b0, 4), std::invalid_argument);
  EXPECT_THROW(TipJacobianInCoefficients(robot, Eigen::VectorXd::Zero(3), b0, 2),
               std::invalid_argument);
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(9, 9);
  try {
    AddTipHessianInCoefficients(robot, q, b0, Eigen::Vector3d::Ones(), &h);
    ADD_FAILURE() << "a 9 × 9 Hessian for 2 joints of 5 coefficients was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("10 × 10"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace springtune::internal
