// Inverse dynamics against physics.md's two-link formulas and an independent Lagrangian
// formulation for three links; ḟ and f̈ along a trajectory against central differences;
// kinematics.
#include "springtune/core/dynamics.hpp"
#include "springtune/core/rnea.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "springtune/core/actuation.hpp"
#include "springtune/core/trajectory.hpp"
#include "test_arms.hpp"

namespace springtune {
namespace {

using testing::PaperArm;
using testing::SpatialOnly;
using testing::ThreeLinkArm;

// physics.md §1, n = 2, written out literally.
std::array<double, 2> PaperFormula(const ArmModel& arm, const double* q, const double* dq,
                                   const double* ddq) {
  const Link& L1 = arm.links[0];
  const Link& L2 = arm.links[1];
  const double l1 = L1.length, m1 = L1.mass, c1 = L1.com, I1 = L1.inertia;
  const double m2 = L2.mass, c2 = L2.com, I2 = L2.inertia;
  const double g = arm.gravity();
  const double h = m2 * l1 * c2;
  const double M11 =
      I1 + I2 + m1 * c1 * c1 + m2 * (l1 * l1 + c2 * c2 + 2 * l1 * c2 * std::cos(q[1]));
  const double M12 = I2 + m2 * (c2 * c2 + l1 * c2 * std::cos(q[1]));
  const double M22 = I2 + m2 * c2 * c2;
  const double C1 = -h * std::sin(q[1]) * (2 * dq[0] * dq[1] + dq[1] * dq[1]);
  const double C2 = h * std::sin(q[1]) * dq[0] * dq[0];
  const double g1 = (m1 * c1 + m2 * l1) * g * std::cos(q[0]) + m2 * c2 * g * std::cos(q[0] + q[1]);
  const double g2 = m2 * c2 * g * std::cos(q[0] + q[1]);
  return {M11 * ddq[0] + M12 * ddq[1] + C1 + L1.damping * dq[0] + g1,
          M12 * ddq[0] + M22 * ddq[1] + C2 + L2.damping * dq[1] + g2};
}

TEST(InverseDynamics, MatchesPaperFormulasForTwoLinks) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (Plane plane : {Plane::kHorizontal, Plane::kVertical}) {
    ArmModel arm = PaperArm(plane);
    arm.links[1].mass = 0.35;  // unequal links catch swapped indices
    arm.links[1].com = 0.07;
    arm.links[0].damping = 0.02;
    // The planar fast path and the spatial kernel on the same arm.
    for (const RobotModel& robot : {RobotModel(arm), SpatialOnly(arm)}) {
      DynamicsData<double> data(robot);
      for (int trial = 0; trial < 200; ++trial) {
        double q[2] = {u(rng), u(rng)}, dq[2] = {u(rng), u(rng)}, ddq[2] = {u(rng), u(rng)};
        double tau[2];
        InverseDynamics(robot, data, q, dq, ddq, tau);
        const auto ref = PaperFormula(arm, q, dq, ddq);
        for (int j = 0; j < 2; ++j) {
          EXPECT_NEAR(tau[j], ref[j], 1e-13 * (1.0 + std::fabs(ref[j])))
              << "joint " << j << (robot.is_planar() ? " planar" : " spatial");
        }
      }
    }
  }
}

// Independent formulation for any n: M(q) from centre-of-mass Jacobians, C q̇ from Christoffel
// symbols of M (its q-derivatives by central differences), gravity from the potential's gradient.
struct Lagrangian {
  const ArmModel& arm;

  Eigen::MatrixXd Mass(const Eigen::VectorXd& q) const {
    const int n = arm.dof();
    Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n, n);
    for (int j = 0; j < n; ++j) {
      Eigen::MatrixXd Jv = ComJacobian(q, j);
      Eigen::RowVectorXd Jw = Eigen::RowVectorXd::Zero(n);
      Jw.head(j + 1).setOnes();
      M += arm.links[j].mass * Jv.transpose() * Jv + arm.links[j].inertia * Jw.transpose() * Jw;
    }
    return M;
  }

  Eigen::MatrixXd ComJacobian(const Eigen::VectorXd& q, int j) const {
    const int n = arm.dof();
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(2, n);
    std::vector<double> phi(n);
    double acc = 0.0;
    for (int i = 0; i < n; ++i) phi[i] = (acc += q(i));
    for (int k = 0; k <= j; ++k) {
      for (int i = k; i <= j; ++i) {
        const double r = (i < j) ? arm.links[i].length : arm.links[i].com;
        J(0, k) += -r * std::sin(phi[i]);
        J(1, k) += r * std::cos(phi[i]);
      }
    }
    return J;
  }

  Eigen::VectorXd Forces(const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                         const Eigen::VectorXd& ddq) const {
    const int n = arm.dof();
    const double h = 1e-6;
    std::vector<Eigen::MatrixXd> dM(n);
    for (int k = 0; k < n; ++k) {
      Eigen::VectorXd qp = q, qm = q;
      qp(k) += h;
      qm(k) -= h;
      dM[k] = (Mass(qp) - Mass(qm)) / (2 * h);
    }
    Eigen::VectorXd tau = Mass(q) * ddq;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) {
          tau(i) += (dM[k](i, j) - 0.5 * dM[i](j, k)) * dq(j) * dq(k);
        }
      }
      tau(i) += arm.links[i].damping * dq(i);
    }
    for (int j = 0; j < n; ++j) {
      tau += arm.links[j].mass * arm.gravity() * ComJacobian(q, j).row(1).transpose();
    }
    return tau;
  }
};

TEST(InverseDynamics, ThreeLinksMatchLagrangianFormulation) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (Plane plane : {Plane::kHorizontal, Plane::kVertical}) {
    const ArmModel arm = ThreeLinkArm(plane);
    const Lagrangian lagrange{arm};
    for (const RobotModel& robot : {RobotModel(arm), SpatialOnly(arm)}) {
      DynamicsData<double> data(robot);
      for (int trial = 0; trial < 50; ++trial) {
        Eigen::Vector3d q(u(rng), u(rng), u(rng)), dq(u(rng), u(rng), u(rng)),
            ddq(u(rng), u(rng), u(rng));
        Eigen::Vector3d tau;
        InverseDynamics(robot, data, q.data(), dq.data(), ddq.data(), tau.data());
        const Eigen::VectorXd ref = lagrange.Forces(q, dq, ddq);
        for (int j = 0; j < 3; ++j) EXPECT_NEAR(tau(j), ref(j), 1e-7 * (1 + std::fabs(ref(j))));
      }
    }
  }
}

TEST(InverseDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  const ArmModel arm = ThreeLinkArm();
  const Eigen::Matrix3d m = MassMatrix(arm, Eigen::Vector3d(0.3, -1.1, 0.7));
  EXPECT_NEAR((m - m.transpose()).norm(), 0.0, 1e-15);
  EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(m).eigenvalues().minCoeff(), 0.0);
  const Lagrangian lagrange{arm};
  EXPECT_NEAR((m - lagrange.Mass(Eigen::Vector3d(0.3, -1.1, 0.7))).norm(), 0.0, 1e-14);
}

// f(t) along the trajectory by plain double evaluations, for the finite-difference reference.
Eigen::VectorXd LoadAt(const ArmModel& arm, const FourierTrajectory& traj, double t) {
  const Eigen::MatrixXd x = EvaluateAt(traj, t);
  const RobotModel robot(arm);
  DynamicsData<double> data(robot);
  Eigen::VectorXd q = x.col(0), dq = x.col(1), ddq = x.col(2), f(arm.dof());
  InverseDynamics(robot, data, q.data(), dq.data(), ddq.data(), f.data());
  return f;
}

TEST(LoadDerivatives, MatchCentralDifferences) {
  // Fourth-order central differences with h = 5e-4 s: truncation (ω h)⁴ ≈ 1e-7 relative for the
  // highest harmonics the nonlinear load carries here, rounding ε/h² ≈ 1e-9 for f̈. The exact
  // Taylor values must agree to 1e-6 relative (scaled by the signal's magnitude).
  for (Plane plane : {Plane::kHorizontal, Plane::kVertical}) {
    const ArmModel arm = ThreeLinkArm(plane);
    const FourierTrajectory traj = testing::RandomTrajectory(3, 4, 1.7, 3);
    const int M = 16;
    const Kinematics kin = SampleKinematics(traj, M);
    const LoadProfile load = ComputeLoad(arm, kin);
    for (int m = 0; m < M; ++m) {
      const double t = kin.time(m);
      const double h = 5e-4;
      const Eigen::VectorXd f2 = LoadAt(arm, traj, t + 2 * h), f1 = LoadAt(arm, traj, t + h);
      const Eigen::VectorXd g1 = LoadAt(arm, traj, t - h), g2 = LoadAt(arm, traj, t - 2 * h);
      const Eigen::VectorXd f0 = LoadAt(arm, traj, t);
      const Eigen::VectorXd df = (-f2 + 8 * f1 - 8 * g1 + g2) / (12 * h);
      const Eigen::VectorXd ddf = (-f2 + 16 * f1 - 30 * f0 + 16 * g1 - g2) / (12 * h * h);
      const double scale_d = load.df.cwiseAbs().maxCoeff();
      const double scale_dd = load.ddf.cwiseAbs().maxCoeff();
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(load.f(j, m), f0(j), 1e-12 * (1 + std::fabs(f0(j))));
        EXPECT_NEAR(load.df(j, m), df(j), 1e-6 * scale_d);
        EXPECT_NEAR(load.ddf(j, m), ddf(j), 1e-6 * scale_dd);
      }
    }
  }
}

TEST(Kinematics, InverseOfThePapersPickAndPlacePoints) {
  const ArmModel arm = PaperArm();
  std::array<double, 2> q;
  // Table III: (11.25, 6.9) cm is q = (1.4, −1.7), (−10.17, 8.42) cm is q = (1.6, 1.7); both
  // elbow up (the elbow above the line from the base to the point).
  ASSERT_TRUE(InverseKinematics2(arm, {0.1125, 0.069}, Elbow::kUp, &q));
  EXPECT_NEAR(q[0], 1.4, 5e-3);
  EXPECT_NEAR(q[1], -1.7, 5e-3);
  ASSERT_TRUE(InverseKinematics2(arm, {-0.1017, 0.0842}, Elbow::kUp, &q));
  EXPECT_NEAR(q[0], 1.6, 5e-3);
  EXPECT_NEAR(q[1], 1.7, 5e-3);
  for (Elbow e : {Elbow::kUp, Elbow::kDown}) {
    for (const std::array<double, 2>& p :
         {std::array<double, 2>{0.12, 0.05}, std::array<double, 2>{-0.05, -0.13},
          std::array<double, 2>{0.0, 0.15}}) {
      ASSERT_TRUE(InverseKinematics2(arm, p, e, &q));
      const auto back = ForwardKinematics(arm, q.data());
      EXPECT_NEAR(back[0], p[0], 1e-14);
      EXPECT_NEAR(back[1], p[1], 1e-14);
    }
  }
  EXPECT_FALSE(InverseKinematics2(arm, {0.25, 0.0}, Elbow::kUp, &q));  // beyond l1 + l2
}

}  // namespace
}  // namespace springtune
