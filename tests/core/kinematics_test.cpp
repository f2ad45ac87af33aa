// Forward kinematics of the tip (kinematics.hpp) against a product of homogeneous transforms
// written here from the RobotModel fields, and its exact Jacobian and weighted Hessian against
// eighth-order central differences; the planar arm's tip against ForwardKinematics
// (dynamics.hpp). The robots are test_robots.hpp's, shared with spatial_dynamics_test.cpp.
#include "springtune/core/kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "central_differences.hpp"
#include "springtune/core/dynamics.hpp"
#include "springtune/core/robot_model.hpp"
#include "test_arms.hpp"
#include "test_robots.hpp"

namespace springtune {
namespace {

using testing::FirstDerivative;
using testing::Homogeneous;
using testing::OwnChain;
using testing::OwnForward;
using testing::Random;
using testing::RandomChain;
using testing::RandomPlanarArm;
using testing::Report;
using testing::TiltedThreeLink;
using testing::Ur5Like;

constexpr double kPi = 3.14159265358979323846;

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

std::vector<RobotModel> SpatialRobots() {
  return {Ur5Like(), TiltedThreeLink(), RandomChain(4, 81), RandomChain(7, 82)};
}

// Rounding of a chain of n transforms: ε n |p|; 1e-14 of the reach leaves room.
TEST(Kinematics, TipPoseIsTheTransformProduct) {
  std::mt19937 rng(3);
  double worst = 0.0;
  for (const RobotModel& robot : SpatialRobots()) {
    const int n = robot.dof();
    const double reach = robot.reach() + 1.0;
    for (int trial = 0; trial < 50; ++trial) {
      const Eigen::VectorXd q = Random(n, kPi, rng);
      const OwnChain own = OwnForward(robot, q);
      const Eigen::Matrix4d tip =
          own.body.back() * Homogeneous(robot.tip_rotation, robot.tip_translation);
      const Eigen::Vector3d p = TipPosition(robot, q);
      EXPECT_LE(MaxAbs(p - tip.topRightCorner<3, 1>()), 1e-14 * reach) << p.transpose();
      worst = std::max(worst, MaxAbs(p - tip.topRightCorner<3, 1>()) / reach);
      const ChainPoses poses = ForwardPoses(robot, q);
      EXPECT_LE(MaxAbs(poses.tip - p), 0.0);
      // reach() bounds the distance of the tip from joint 1's origin.
      EXPECT_LE((p - poses.origin[0]).norm(), robot.reach() * (1.0 + 1e-12));
      EXPECT_LE(MaxAbs(poses.tip_rotation - tip.topLeftCorner<3, 3>()), 1e-14);
      for (int j = 0; j < n; ++j) {
        EXPECT_LE(MaxAbs(poses.rotation[j] - own.body[j].topLeftCorner<3, 3>()), 1e-14);
        EXPECT_LE(MaxAbs(poses.origin[j] - own.body[j].topRightCorner<3, 1>()), 1e-14 * reach);
        EXPECT_LE(MaxAbs(poses.axis[j] - own.axis[j]), 1e-14);
      }
    }
  }
  Report("max_rel_err", worst);
}

// The tip is a trigonometric polynomial of degree 1 in each single joint angle (p = A + B cos q_k
// + C sin q_k with the others fixed), and so is each column of the Jacobian: along a coordinate
// the eighth-order stencil's truncation h⁸/630 ≈ 2e-19 at h = 1e-2 is nil, and rounding
// ε |p| Σ|w| / h ≈ 2e-14 |p|. Tolerance 1e-12 of the reach (resp. of the weighted Jacobian).
TEST(Kinematics, TipJacobianMatchesCentralDifferences) {
  std::mt19937 rng(4);
  double worst = 0.0;
  for (const RobotModel& robot : SpatialRobots()) {
    const int n = robot.dof();
    const double reach = robot.reach();
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = Random(n, kPi, rng);
      const Eigen::MatrixXd jac = TipJacobian(robot, q);
      ASSERT_EQ(jac.rows(), 3);
      ASSERT_EQ(jac.cols(), n);
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
        const Eigen::Vector3d ref = FirstDerivative<Eigen::Vector3d>(
            [&](double s) { return TipPosition(robot, q + s * e); }, 1e-2);
        EXPECT_LE(MaxAbs(jac.col(k) - ref), 1e-12 * reach) << "column " << k;
        worst = std::max(worst, MaxAbs(jac.col(k) - ref) / reach);
      }
    }
  }
  Report("max_rel_err", worst);
}

TEST(Kinematics, TipHessianMatchesCentralDifferencesOfTheJacobian) {
  std::mt19937 rng(6);
  double worst = 0.0;
  for (const RobotModel& robot : SpatialRobots()) {
    const int n = robot.dof();
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::VectorXd q = Random(n, kPi, rng);
      const Eigen::Vector3d w = Random(3, 2.0, rng);
      const Eigen::MatrixXd hess = TipHessian(robot, q, w);
      ASSERT_EQ(hess.rows(), n);
      ASSERT_EQ(hess.cols(), n);
      EXPECT_EQ(hess, hess.transpose());
      // Row k of Σ_c w_c ∂²p_c/∂q∂q is ∂(wᵀ J)/∂q_k.
      Eigen::MatrixXd ref(n, n);
      for (int k = 0; k < n; ++k) {
        const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, k);
        ref.row(k) = FirstDerivative<Eigen::RowVectorXd>(
            [&](double s) {
              return Eigen::RowVectorXd(w.transpose() * TipJacobian(robot, q + s * e));
            },
            1e-2);
      }
      const double scale = MaxAbs(ref);
      EXPECT_LE(MaxAbs(hess - ref), 1e-12 * scale) << hess << "\n\n" << ref;
      worst = std::max(worst, MaxAbs(hess - ref) / scale);
    }
  }
  Report("max_rel_err", worst);
}

TEST(Kinematics, PlanarArmTipIsForwardKinematicsInThePlane) {
  std::mt19937 rng(8);
  for (int n : {1, 2, 3, 5}) {
    const ArmModel arm = RandomPlanarArm(n, Plane::kVertical, 90 + n);
    for (const RobotModel& robot : {RobotModel(arm), testing::SpatialOnly(arm)}) {
      for (int trial = 0; trial < 30; ++trial) {
        const Eigen::VectorXd q = Random(n, kPi, rng);
        const std::array<double, 2> ref = ForwardKinematics(arm, q.data());
        const Eigen::Vector3d p = TipPosition(robot, q);
        EXPECT_NEAR(p.x(), ref[0], 1e-14 * robot.reach());
        EXPECT_NEAR(p.y(), ref[1], 1e-14 * robot.reach());
        EXPECT_EQ(p.z(), 0.0);
        EXPECT_EQ(TipJacobian(robot, q).row(2).cwiseAbs().maxCoeff(), 0.0);
      }
    }
  }
}

}  // namespace
}  // namespace springtune
