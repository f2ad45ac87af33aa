// The spatial Newton–Euler kernel (rnea.hpp) held exact by formulations that share no code
// with it: forward kinematics written here as products of homogeneous transforms, the mass
// matrix composed from body Jacobians, the Euler–Lagrange equations with the derivatives of
// that mass matrix and of the potential by eighth-order central differences, and the power
// balance d/dt(T + V) = τ·q̇ along a trajectory. Also: the planar arm through the spatial
// kernel, the exact ḟ and f̈ along a trajectory, forward dynamics as the inverse, and
// RobotModel::Validate.
#include "springtune/core/rnea.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "central_differences.hpp"
#include "springtune/core/actuation.hpp"
#include "springtune/core/dual.hpp"
#include "springtune/core/dynamics.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/trajectory.hpp"
#include "test_arms.hpp"
#include "test_robots.hpp"

namespace springtune {
namespace {

using testing::Apply;
using testing::OwnChain;
using testing::OwnForward;
using testing::Random;
using testing::RandomChain;
using testing::RandomPlanarArm;
using testing::Report;
using testing::TiltedThreeLink;
using testing::Undamped;
using testing::Ur5Like;

using testing::RandomTrajectory;
using testing::SpatialOnly;

constexpr double kPi = 3.14159265358979323846;

// --- Independent dynamics -----------------------------------------------------------------------

// M = Σ_j m_j Jv_jᵀ Jv_j + Jω_jᵀ R_j I_j R_jᵀ Jω_j with the COM Jacobian columns a_i × (c_j − o_i)
// and the angular ones a_i, i ≤ j.
Eigen::MatrixXd CompositeMass(const RobotModel& robot, const Eigen::VectorXd& q) {
  const int n = robot.dof();
  const OwnChain c = OwnForward(robot, q);
  Eigen::MatrixXd m = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) {
    const RobotBody& b = robot.bodies[j];
    const Eigen::Vector3d com = Apply(c.body[j], b.com);
    const Eigen::Matrix3d r = c.body[j].topLeftCorner<3, 3>();
    Eigen::MatrixXd jv = Eigen::MatrixXd::Zero(3, n), jw = Eigen::MatrixXd::Zero(3, n);
    for (int i = 0; i <= j; ++i) {
      const Eigen::Vector3d origin = c.body[i].topRightCorner<3, 1>();
      jv.col(i) = c.axis[i].cross(com - origin);
      jw.col(i) = c.axis[i];
    }
    m += b.mass * jv.transpose() * jv + jw.transpose() * r * b.inertia * r.transpose() * jw;
  }
  return m;
}

double Potential(const RobotModel& robot, const Eigen::VectorXd& q) {
  const OwnChain c = OwnForward(robot, q);
  double v = 0.0;
  for (int j = 0; j < robot.dof(); ++j) {
    v -= robot.bodies[j].mass * robot.gravity.dot(Apply(c.body[j], robot.bodies[j].com));
  }
  return v;
}

double Kinetic(const RobotModel& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& dq) {
  return 0.5 * dq.dot(CompositeMass(robot, q) * dq);
}

using testing::FirstDerivative;
using testing::SecondDerivative;

// Euler–Lagrange: τ = M q̈ + Ṁ q̇ − ½ ∂(q̇ᵀ M q̇)/∂q + ∂V/∂q + B q̇. M(q) and V(q) are
// trigonometric polynomials of degree ≤ 2 in each joint angle, so along q + s d (|d_i| ≤ 2 here)
// their frequencies stay below ~2 Σ|d_i| ≲ 25 rad⁻¹: with h = 1e-3 the truncation
// (25 h)⁸/630 ≈ 2e-16 is negligible, and rounding is ≈ ε Σ|w_k| / h ≈ 2e-13 of |M|, |V|.
Eigen::VectorXd LagrangeForces(const RobotModel& robot, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& dq, const Eigen::VectorXd& ddq) {
  const int n = robot.dof();
  const double h = 1e-3;
  const Eigen::MatrixXd dm = FirstDerivative<Eigen::MatrixXd>(
      [&](double s) { return CompositeMass(robot, q + s * dq); }, h);
  Eigen::VectorXd tau = CompositeMass(robot, q) * ddq + dm * dq;
  for (int i = 0; i < n; ++i) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(n, i);
    tau(i) -= 0.5 * FirstDerivative<double>(
                        [&](double s) { return dq.dot(CompositeMass(robot, q + s * e) * dq); }, h);
    tau(i) += FirstDerivative<double>([&](double s) { return Potential(robot, q + s * e); }, h);
    tau(i) += robot.bodies[i].damping * dq(i);
  }
  return tau;
}

// --- Helpers ------------------------------------------------------------------------------------

Eigen::VectorXd Tau(const RobotModel& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                    const Eigen::VectorXd& ddq) {
  DynamicsData<double> data(robot);
  Eigen::VectorXd tau(robot.dof());
  InverseDynamics(robot, data, q.data(), dq.data(), ddq.data(), tau.data());
  return tau;
}

double MaxAbs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

// ‖a − ref‖∞ / ‖ref‖∞.
double RelErr(const Eigen::MatrixXd& a, const Eigen::MatrixXd& ref) {
  return MaxAbs(a - ref) / MaxAbs(ref);
}

// --- Tests --------------------------------------------------------------------------------------

TEST(SpatialDynamics, PowerBalanceAlongTrajectory) {
  // Without damping, d/dt (T + V) = τ·q̇. The energy's time derivative by the eighth-order
  // stencil with h = 1e-3 s: the trajectory's harmonics reach 3 Ω ≈ 9.4 rad/s and the energy,
  // a trigonometric polynomial of degree ≤ 2 in the angles, carries frequencies below
  // ~2 Σ_j max|q̇_j| ≲ 60 rad/s, so the truncation (60 h)⁸/630 ≈ 3e-13 relative; rounding is
  // ε |T + V| Σ|w_k| / h ≈ 2e-13 |T + V| ≈ 1e-11 W with |V| ≲ 60 J, against a power of ~10 W.
  double worst = 0.0;
  const std::vector<RobotModel> robots = {Undamped(Ur5Like()), Undamped(TiltedThreeLink()),
                                          RandomChain(4, 21, false), RandomChain(7, 22, false)};
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const RobotModel& robot = robots[r];
    const int n = robot.dof();
    const FourierTrajectory traj = RandomTrajectory(n, 3, 2.0, 100 + r);
    auto energy = [&](double t) {
      const Eigen::MatrixXd x = EvaluateAt(traj, t);
      return Kinetic(robot, x.col(0), x.col(1)) + Potential(robot, x.col(0));
    };
    const int samples = 24;
    std::vector<double> power(samples), denergy(samples);
    double scale = 0.0;
    for (int k = 0; k < samples; ++k) {
      const double t = traj.period * k / samples;
      const Eigen::MatrixXd x = EvaluateAt(traj, t);
      power[k] = Tau(robot, x.col(0), x.col(1), x.col(2)).dot(x.col(1));
      denergy[k] = FirstDerivative<double>([&](double s) { return energy(t + s); }, 1e-3);
      scale = std::max(scale, std::fabs(power[k]));
    }
    ASSERT_GT(scale, 1.0) << "robot " << r << ": a trajectory that does no work tests nothing";
    for (int k = 0; k < samples; ++k) {
      EXPECT_NEAR(power[k], denergy[k], 1e-9 * scale) << "robot " << r << ", sample " << k;
      worst = std::max(worst, std::fabs(power[k] - denergy[k]) / scale);
    }
  }
  Report("max_rel_err", worst);
}

TEST(SpatialDynamics, MassMatrixIsSymmetricPositiveDefiniteAndComposite) {
  std::mt19937 rng(5);
  double worst = 0.0;
  for (const RobotModel& robot : {Ur5Like(), TiltedThreeLink(), RandomChain(5, 31)}) {
    for (int trial = 0; trial < 40; ++trial) {
      const Eigen::VectorXd q = Random(robot.dof(), kPi, rng);
      const Eigen::MatrixXd m = MassMatrix(robot, q);
      EXPECT_EQ(m, m.transpose());
      const Eigen::VectorXd eig = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(m).eigenvalues();
      EXPECT_GT(eig.minCoeff(), 1e-9 * eig.maxCoeff());
      const Eigen::MatrixXd ref = CompositeMass(robot, q);
      EXPECT_LE(RelErr(m, ref), 1e-12) << "q = " << q.transpose();
      worst = std::max(worst, RelErr(m, ref));
    }
  }
  Report("max_rel_err", worst);
}

TEST(SpatialDynamics, InverseDynamicsMatchesLagrangian) {
  std::mt19937 rng(9);
  double worst = 0.0;
  for (const RobotModel& robot : {Ur5Like(), TiltedThreeLink(), RandomChain(6, 41)}) {
    const int n = robot.dof();
    for (int trial = 0; trial < 12; ++trial) {
      const Eigen::VectorXd q = Random(n, kPi, rng), dq = Random(n, 2.0, rng),
                            ddq = Random(n, 3.0, rng);
      const Eigen::VectorXd tau = Tau(robot, q, dq, ddq);
      const Eigen::VectorXd ref = LagrangeForces(robot, q, dq, ddq);
      EXPECT_LE(RelErr(tau, ref), 1e-9)
          << "tau = " << tau.transpose() << "\nref = " << ref.transpose();
      worst = std::max(worst, RelErr(tau, ref));
    }
  }
  Report("max_rel_err", worst);
}

TEST(SpatialDynamics, BiasForcesAreInverseDynamicsWithoutAcceleration) {
  std::mt19937 rng(13);
  const RobotModel robot = Ur5Like();
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = Random(6, kPi, rng), dq = Random(6, 2.0, rng),
                          ddq = Random(6, 3.0, rng);
    const Eigen::VectorXd tau = Tau(robot, q, dq, ddq);
    const Eigen::VectorXd split = MassMatrix(robot, q) * ddq + BiasForces(robot, q, dq);
    EXPECT_LE(RelErr(split, tau), 1e-13);
  }
}

TEST(SpatialDynamics, PlanarArmAsSpatialChainMatchesPlanarKernel) {
  std::mt19937 rng(17);
  double worst = 0.0, worst_load = 0.0, worst_mass = 0.0;
  for (int n : {1, 2, 3, 5}) {
    for (Plane plane : {Plane::kHorizontal, Plane::kVertical}) {
      const ArmModel arm = RandomPlanarArm(n, plane, 50 + n);
      const RobotModel planar(arm), spatial = SpatialOnly(arm);
      ASSERT_TRUE(planar.is_planar());
      ASSERT_FALSE(spatial.is_planar());
      for (int trial = 0; trial < 50; ++trial) {
        const Eigen::VectorXd q = Random(n, kPi, rng), dq = Random(n, 2.0, rng),
                              ddq = Random(n, 3.0, rng);
        const Eigen::VectorXd ref = Tau(planar, q, dq, ddq);
        const Eigen::VectorXd tau = Tau(spatial, q, dq, ddq);
        EXPECT_LE(RelErr(tau, ref), 1e-12) << n << " links, plane " << static_cast<int>(plane);
        worst = std::max(worst, RelErr(tau, ref));
        // MassMatrix runs the spatial kernel on either; its columns are the planar kernel's
        // τ(q, 0, e_i) − τ(q, 0, 0) (no velocity: no damping, the gravity cancels).
        const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
        Eigen::MatrixXd columns(n, n);
        for (int i = 0; i < n; ++i) {
          columns.col(i) =
              Tau(planar, q, zero, Eigen::VectorXd::Unit(n, i)) - Tau(planar, q, zero, zero);
        }
        EXPECT_LE(RelErr(MassMatrix(planar, q), columns), 1e-12);
        worst_mass = std::max(worst_mass, RelErr(MassMatrix(planar, q), columns));
      }
      // f, ḟ, f̈ by Taylor<2> arithmetic through both kernels.
      const Kinematics kin = SampleKinematics(RandomTrajectory(n, 3, 1.5, 60 + n), 20);
      const LoadProfile a = ComputeLoad(planar, kin), b = ComputeLoad(spatial, kin);
      EXPECT_LE(RelErr(b.f, a.f), 1e-12);
      EXPECT_LE(RelErr(b.df, a.df), 1e-12);
      EXPECT_LE(RelErr(b.ddf, a.ddf), 1e-12);
      worst_load =
          std::max({worst_load, RelErr(b.f, a.f), RelErr(b.df, a.df), RelErr(b.ddf, a.ddf)});
    }
  }
  Report("max_rel_err", worst);
  Report("max_rel_err_load", worst_load);
  Report("max_rel_err_mass", worst_mass);
}

// f(t) along the trajectory by plain double evaluations.
Eigen::VectorXd LoadAt(const RobotModel& robot, const FourierTrajectory& traj, double t) {
  const Eigen::MatrixXd x = EvaluateAt(traj, t);
  return Tau(robot, x.col(0), x.col(1), x.col(2));
}

TEST(SpatialDynamics, LoadDerivativesMatchCentralDifferences) {
  // ḟ and f̈ of ComputeLoad (Taylor<2>, exact) against eighth-order central differences of f(t).
  // The load is a trigonometric polynomial in the angles times polynomials in q̇, q̈ of a
  // trajectory with harmonics ≤ 3 Ω ≈ 9.4 rad/s; its frequencies stay below ~60 rad/s. ḟ with
  // h = 1e-3 s: truncation (60 h)⁸/630 ≈ 3e-13, rounding ε |f| Σ|w| / h ≈ 2e-13 |f|; tolerance
  // 1e-10 of max|ḟ|. f̈ with h = 2e-3 s: truncation (60 h)⁸/3150 ≈ 1.4e-10, rounding
  // ε |f| Σ|v| / h² ≈ 2e-10 |f| (|f| ≲ |f̈| here); tolerance 1e-9 of max|f̈|. (Observed: ~1e-13
  // and ~1e-11: the high harmonics are small.)
  double worst_d = 0.0, worst_dd = 0.0;
  for (const RobotModel& robot : {Ur5Like(), TiltedThreeLink()}) {
    const int n = robot.dof();
    const FourierTrajectory traj = RandomTrajectory(n, 3, 2.0, 70 + n);
    const int samples = 16;
    const Kinematics kin = SampleKinematics(traj, samples);
    const LoadProfile load = ComputeLoad(robot, kin);
    const double scale_d = MaxAbs(load.df), scale_dd = MaxAbs(load.ddf);
    for (int m = 0; m < samples; ++m) {
      const double t = kin.time(m);
      auto f = [&](double s) { return LoadAt(robot, traj, t + s); };
      const Eigen::VectorXd f0 = f(0.0);
      const Eigen::VectorXd df = FirstDerivative<Eigen::VectorXd>(f, 1e-3);
      const Eigen::VectorXd ddf = SecondDerivative<Eigen::VectorXd>(f, 2e-3);
      for (int j = 0; j < n; ++j) {
        EXPECT_NEAR(load.f(j, m), f0(j), 1e-13 * MaxAbs(load.f));
        EXPECT_NEAR(load.df(j, m), df(j), 1e-10 * scale_d) << "joint " << j << ", sample " << m;
        EXPECT_NEAR(load.ddf(j, m), ddf(j), 1e-9 * scale_dd) << "joint " << j << ", sample " << m;
        worst_d = std::max(worst_d, std::fabs(load.df(j, m) - df(j)) / scale_d);
        worst_dd = std::max(worst_dd, std::fabs(load.ddf(j, m) - ddf(j)) / scale_dd);
      }
    }
  }
  Report("max_rel_err_df", worst_d);
  Report("max_rel_err_ddf", worst_dd);
}

// ∂(f, ḟ, f̈)/∂q_k^(r) at sample m by Taylor<2, Dual<5>> through InverseDynamics, seeded as the
// co-optimisation seeds it (q_k^(r) enters q.c[r], q̇.c[r−1], q̈.c[r−2], with 1/2 on c[2]).
// Rows 3j + s (s = 0: f_j, 1: ḟ_j, 2: f̈_j), columns 5k + r.
Eigen::MatrixXd DualJacobian(const RobotModel& robot, const Kinematics& kin, int m,
                             Eigen::MatrixXd* values) {
  const int n = robot.dof();
  using D5 = Dual<5>;
  using T = Taylor<2, D5>;
  DynamicsData<T> data(robot);
  std::vector<T> q(n), dq(n), ddq(n), f(n);
  Eigen::MatrixXd jac(3 * n, 5 * n);
  values->resize(3 * n, 1);
  for (int k = 0; k < n; ++k) {
    for (int j = 0; j < n; ++j) {
      q[j].c = {D5(kin.d[0](j, m)), D5(kin.d[1](j, m)), D5(0.5 * kin.d[2](j, m))};
      dq[j].c = {D5(kin.d[1](j, m)), D5(kin.d[2](j, m)), D5(0.5 * kin.d[3](j, m))};
      ddq[j].c = {D5(kin.d[2](j, m)), D5(kin.d[3](j, m)), D5(0.5 * kin.d[4](j, m))};
    }
    q[k].c[0].d[0] = 1.0;
    q[k].c[1].d[1] = dq[k].c[0].d[1] = 1.0;
    q[k].c[2].d[2] = 0.5;
    dq[k].c[1].d[2] = ddq[k].c[0].d[2] = 1.0;
    dq[k].c[2].d[3] = 0.5;
    ddq[k].c[1].d[3] = 1.0;
    ddq[k].c[2].d[4] = 0.5;
    InverseDynamics(robot, data, q.data(), dq.data(), ddq.data(), f.data());
    for (int j = 0; j < n; ++j) {
      for (int s = 0; s < 3; ++s) {
        const double factor = s == 2 ? 2.0 : 1.0;
        (*values)(3 * j + s) = factor * f[j].c[s].v;
        for (int r = 0; r < 5; ++r) jac(3 * j + s, 5 * k + r) = factor * f[j].c[s].d[r];
      }
    }
  }
  return jac;
}

TEST(SpatialDynamics, DualGradientsMatchCentralDifferences) {
  // The same Jacobian by eighth-order central differences of ComputeLoad (Taylor<2>) in the
  // sample's kinematics, h = 1e-3: the load is a trigonometric polynomial (degree ≤ 2 per joint)
  // in q and a polynomial of degree ≤ 2 in the higher derivatives, so truncation is nil and
  // rounding ≈ ε |f_s| Σ|w| / h ≈ 4e-13 |f_s| for each output f_s ∈ {f, ḟ, f̈}. Per (output,
  // column) block, over the joints, the tolerance is 1e-9 of the block's largest entry (the
  // blocks differ in units) plus 1e-10 |f_s| for the rounding; blocks that vanish (∂f/∂q⁗, ...)
  // must be ~0. Reported: the error relative to the block's scale + 1e-3 |f_s|.
  double worst = 0.0, worst_planar = 0.0;
  const ArmModel arm = RandomPlanarArm(3, Plane::kVertical, 77);
  const std::vector<RobotModel> robots = {Ur5Like(), TiltedThreeLink(), SpatialOnly(arm)};
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const RobotModel& robot = robots[i];
    const bool planar_twin = i == 2;
    const int n = robot.dof();
    const Kinematics kin = SampleKinematics(RandomTrajectory(n, 3, 2.0, 90 + n), 4);
    const LoadProfile load = ComputeLoad(robot, kin);
    for (int m = 0; m < kin.samples(); ++m) {
      Eigen::MatrixXd values;
      const Eigen::MatrixXd jac = DualJacobian(robot, kin, m, &values);
      // The dual path's values are the load's, to the few ulp of the sweep's vectorised sin
      // and cos (lanes.hpp) against libm's.
      for (int j = 0; j < n; ++j) {
        EXPECT_NEAR(values(3 * j), load.f(j, m), 1e-13 * (1.0 + std::fabs(load.f(j, m))));
        EXPECT_NEAR(values(3 * j + 1), load.df(j, m), 1e-13 * (1.0 + std::fabs(load.df(j, m))));
        EXPECT_NEAR(values(3 * j + 2), load.ddf(j, m), 1e-13 * (1.0 + std::fabs(load.ddf(j, m))));
      }
      Eigen::MatrixXd ref(3 * n, 5 * n);
      for (int k = 0; k < n; ++k) {
        for (int r = 0; r < 5; ++r) {
          auto at = [&](double h) {
            Kinematics moved = kin;
            moved.d[r](k, m) += h;
            const LoadProfile l = ComputeLoad(robot, moved);
            Eigen::VectorXd out(3 * n);
            for (int j = 0; j < n; ++j) {
              out.segment<3>(3 * j) << l.f(j, m), l.df(j, m), l.ddf(j, m);
            }
            return out;
          };
          ref.col(5 * k + r) = FirstDerivative<Eigen::VectorXd>(at, 1e-3);
        }
      }
      for (int s = 0; s < 3; ++s) {
        // Rounding of the differences scales with the output itself: ε |f_s| Σ|w| / h.
        double output = 0.0;
        for (int j = 0; j < n; ++j) output = std::max(output, std::fabs(values(3 * j + s)));
        for (int c = 0; c < 5 * n; ++c) {
          double scale = 0.0, err = 0.0;
          for (int j = 0; j < n; ++j) {
            scale = std::max(scale, std::fabs(ref(3 * j + s, c)));
            err = std::max(err, std::fabs(jac(3 * j + s, c) - ref(3 * j + s, c)));
          }
          EXPECT_LE(err, 1e-9 * scale + 1e-10 * output) << "output " << s << ", column " << c;
          worst = std::max(worst, err / (scale + 1e-3 * output));
        }
      }
      if (planar_twin) {
        // The planar fast path's gradients are the spatial kernel's.
        Eigen::MatrixXd planar_values;
        const Eigen::MatrixXd planar = DualJacobian(RobotModel(arm), kin, m, &planar_values);
        EXPECT_LE(RelErr(jac, planar), 1e-12);
        worst_planar = std::max(worst_planar, RelErr(jac, planar));
      }
    }
  }
  Report("max_rel_err", worst);
  Report("max_rel_err_planar", worst_planar);
}

TEST(SpatialDynamics, ForwardDynamicsInvertsInverseDynamics) {
  std::mt19937 rng(23);
  double worst = 0.0;
  // Planar robots too: their bias forces come from the planar kernel, M from the spatial one.
  for (const RobotModel& robot : {Ur5Like(), TiltedThreeLink(), RandomChain(6, 43),
                                  RobotModel(RandomPlanarArm(3, Plane::kVertical, 44))}) {
    const int n = robot.dof();
    for (int trial = 0; trial < 30; ++trial) {
      const Eigen::VectorXd q = Random(n, kPi, rng), dq = Random(n, 2.0, rng),
                            ddq = Random(n, 3.0, rng);
      const Eigen::VectorXd back = ForwardDynamics(robot, q, dq, Tau(robot, q, dq, ddq));
      EXPECT_LE(MaxAbs(back - ddq), 1e-10) << back.transpose() << "\n" << ddq.transpose();
      worst = std::max(worst, MaxAbs(back - ddq));
    }
  }
  Report("max_abs_err", worst);
}

// --- RobotModel::Validate -----------------------------------------------------------------------

std::string ValidationError(const RobotModel& robot) {
  try {
    robot.Validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(RobotModelValidate, AcceptsValidModels) {
  EXPECT_NO_THROW(Ur5Like().Validate());
  EXPECT_NO_THROW(TiltedThreeLink().Validate());
  for (unsigned seed = 0; seed < 5; ++seed) EXPECT_NO_THROW(RandomChain(6, seed).Validate());
  EXPECT_NO_THROW(RobotModel(testing::ThreeLinkArm()).Validate());
  EXPECT_NO_THROW(SpatialOnly(testing::ThreeLinkArm()).Validate());  // PSD inertia of a rod
}

TEST(RobotModelValidate, RejectsBadBodiesNamingTheJoint) {
  struct Case {
    int joint;
    const char* field;  // a word the message must contain
    void (*spoil)(RobotBody&);
  };
  const Case cases[] = {
      {1, "axis", [](RobotBody& b) { b.axis.setZero(); }},
      {4, "axis", [](RobotBody& b) { b.axis = Eigen::Vector3d(0.0, 2.0, 0.0); }},
      {2, "axis", [](RobotBody& b) { b.axis = Eigen::Vector3d(0.0, 1.0, 1e-4); }},
      {2, "mass", [](RobotBody& b) { b.mass = -0.5; }},
      {3, "inertia",
       [](RobotBody& b) {  // positive diagonal, eigenvalues −0.01, 0.03, 0.05
         b.inertia << 0.01, 0.02, 0.0, 0.02, 0.01, 0.0, 0.0, 0.0, 0.05;
       }},
      {5, "inertia", [](RobotBody& b) { b.inertia(0, 1) += 1e-3; }},  // not symmetric
      {0, "damping", [](RobotBody& b) { b.damping = -0.1; }},
      {1, "rotation", [](RobotBody& b) { b.rotation *= 1.01; }},
      {4, "rotation", [](RobotBody& b) { b.rotation.col(2) *= -1.0; }},  // a reflection
      {3, "rotation", [](RobotBody& b) { b.rotation(0, 1) += 1e-3; }},   // a shear
  };
  for (const Case& c : cases) {
    RobotModel robot = Ur5Like();
    c.spoil(robot.bodies[c.joint]);
    const std::string message = ValidationError(robot);
    const std::string& name = robot.bodies[c.joint].joint_name;
    EXPECT_NE(message.find(name), std::string::npos) << "message: '" << message << "'";
    EXPECT_NE(message.find("joint " + std::to_string(c.joint + 1)), std::string::npos) << message;
    EXPECT_NE(message.find(c.field), std::string::npos) << message;
  }
}

}  // namespace
}  // namespace springtune
