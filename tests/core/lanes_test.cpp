// The four-lane coefficient types of the load sweep (lanes.hpp): their vectorised sin and cos
// against libm, the libm fallback outside the fast range and for non-finite lanes, and the two
// layouts giving the same bits; and the load they produce (ComputeJointSignals, which picks the
// layout the processor runs) against the scalar Newton–Euler kernel sample by sample.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/lanes.hpp"
#include "springtune/core/rnea.hpp"
#include "test_arms.hpp"

namespace springtune {
namespace {

// Distance in units in the last place (same-sign doubles; across zero, by magnitude sum).
double UlpDistance(double a, double b) {
  if (a == b) return 0.0;
  const double ulp =
      std::nextafter(std::fabs(b), std::numeric_limits<double>::infinity()) - std::fabs(b);
  return std::fabs(a - b) / ulp;
}

template <typename L>
void ExpectSinCosNearLibm(const std::vector<double>& xs, double max_ulp, double abs_floor) {
  for (std::size_t i = 0; i + 4 <= xs.size(); i += 4) {
    L x;
    for (int l = 0; l < 4; ++l) x.Set(l, xs[i + l]);
    L s, c;
    SinCos(x, &s, &c);
    for (int l = 0; l < 4; ++l) {
      const double v = xs[i + l];
      // Near a zero of sin or cos the relative measure is meaningless: there an absolute
      // error of an ulp of 1 is what any libm-free reduction gives.
      if (std::fabs(std::sin(v)) > abs_floor) {
        EXPECT_LE(UlpDistance(s[l], std::sin(v)), max_ulp) << "sin(" << v << ")";
      } else {
        EXPECT_NEAR(s[l], std::sin(v), 2e-16) << "sin(" << v << ")";
      }
      if (std::fabs(std::cos(v)) > abs_floor) {
        EXPECT_LE(UlpDistance(c[l], std::cos(v)), max_ulp) << "cos(" << v << ")";
      } else {
        EXPECT_NEAR(c[l], std::cos(v), 2e-16) << "cos(" << v << ")";
      }
    }
  }
}

std::vector<double> Arguments(double range, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-range, range);
  std::vector<double> xs(count);
  for (double& x : xs) x = u(rng);
  return xs;
}

TEST(Lanes, SinCosWithinTwoUlpOfLibmOverJointAngles) {
  ExpectSinCosNearLibm<Lanes>(Arguments(10.0, 40000, 1), 2.0, 1e-3);
  ExpectSinCosNearLibm<WideLanes>(Arguments(10.0, 40000, 2), 2.0, 1e-3);
}

TEST(Lanes, SinCosWithinTwoUlpOfLibmUpToTheFastBound) {
  ExpectSinCosNearLibm<Lanes>(Arguments(lanes_detail::kFastTrigBound, 40000, 3), 2.0, 1e-3);
}

TEST(Lanes, SinCosExactAtQuadrantPoints) {
  Lanes x;
  x.Set(0, 0.0);
  x.Set(1, -0.0);
  x.Set(2, 1e-300);
  x.Set(3, 1e-8);
  Lanes s, c;
  SinCos(x, &s, &c);
  EXPECT_EQ(s[0], 0.0);
  EXPECT_EQ(c[0], 1.0);
  EXPECT_EQ(s[1], 0.0);  // the sign of a zero is not kept: nothing downstream reads it
  EXPECT_EQ(s[2], 1e-300);
  EXPECT_EQ(c[2], 1.0);
  EXPECT_EQ(s[3], std::sin(1e-8));
  EXPECT_EQ(c[3], std::cos(1e-8));
}

TEST(Lanes, OutOfRangeAndNonFiniteLanesTakeLibm) {
  const double inf = std::numeric_limits<double>::infinity();
  Lanes x;
  x.Set(0, 0.5);
  x.Set(1, 3.0e6);  // beyond kFastTrigBound
  x.Set(2, -1.0e300);
  x.Set(3, 2.0);
  Lanes s, c;
  SinCos(x, &s, &c);
  for (int l = 0; l < 4; ++l) {
    EXPECT_EQ(s[l], std::sin(x[l])) << l;
    EXPECT_EQ(c[l], std::cos(x[l])) << l;
  }
  x.Set(1, inf);
  x.Set(2, std::numeric_limits<double>::quiet_NaN());
  SinCos(x, &s, &c);
  EXPECT_TRUE(std::isnan(s[1]) && std::isnan(c[1]));
  EXPECT_TRUE(std::isnan(s[2]) && std::isnan(c[2]));
  EXPECT_EQ(s[0], std::sin(0.5));
}

TEST(Lanes, BothLayoutsGiveTheSameBits) {
  const std::vector<double> xs = Arguments(50.0, 4000, 4);
  for (std::size_t i = 0; i + 4 <= xs.size(); i += 4) {
    Lanes a;
    WideLanes b;
    for (int l = 0; l < 4; ++l) {
      a.Set(l, xs[i + l]);
      b.Set(l, xs[i + l]);
    }
    Lanes sa, ca;
    WideLanes sb, cb;
    SinCos(a, &sa, &ca);
    SinCos(b, &sb, &cb);
    const Lanes pa = (a * sa - ca) * 0.5 + a;
    const WideLanes pb = (b * sb - cb) * 0.5 + b;
    for (int l = 0; l < 4; ++l) {
      EXPECT_EQ(sa[l], sb[l]);
      EXPECT_EQ(ca[l], cb[l]);
      EXPECT_EQ(pa[l], pb[l]);
    }
  }
}

// The sweep's f, ḟ, f̈ (four samples at a time, the vector sin and cos) against the scalar
// kernel on Taylor<2, double> with libm, at every sample of a grid that does not fill its last
// block, for the planar and the spatial kernel.
TEST(Lanes, LoadSweepMatchesTheScalarKernelSampleBySample) {
  const ArmModel arm = testing::ThreeLinkArm();
  const RobotModel planar(arm);
  RobotModel spatial = planar;
  spatial.planar.reset();  // the same robot through the spatial kernel
  FourierTrajectory t;
  t.period = 1.7;
  t.offset = Eigen::Vector3d(0.4, -0.9, 1.2);
  t.cos_coeff = Eigen::MatrixXd(3, 2);
  t.cos_coeff << 0.7, -0.2, 1.1, 0.3, -0.5, 0.05;
  t.sin_coeff = Eigen::MatrixXd(3, 2);
  t.sin_coeff << 0.1, 0.4, -0.6, 0.2, 0.9, -0.3;
  const int M = 37;
  const Kinematics kin = SampleKinematics(t, M);
  for (const RobotModel* robot : {&planar, static_cast<const RobotModel*>(&spatial)}) {
    Actuation act = testing::SeaActuation(3, 1.0, 100.0, 0.02);
    const std::vector<JointSignals> signals = ComputeJointSignals(*robot, act, t, M);
    const LoadProfile load = ComputeLoad(*robot, kin);
    DynamicsData<Taylor<2>> data(*robot);
    std::vector<Taylor<2>> q(3), dq(3), ddq(3), f(3);
    for (int m = 0; m < M; ++m) {
      for (int j = 0; j < 3; ++j) {
        q[j].c = {kin.d[0](j, m), kin.d[1](j, m), 0.5 * kin.d[2](j, m)};
        dq[j].c = {kin.d[1](j, m), kin.d[2](j, m), 0.5 * kin.d[3](j, m)};
        ddq[j].c = {kin.d[2](j, m), kin.d[3](j, m), 0.5 * kin.d[4](j, m)};
      }
      InverseDynamics(*robot, data, q.data(), dq.data(), ddq.data(), f.data());
      for (int j = 0; j < 3; ++j) {
        const double scale =
            1.0 + std::fabs(f[j].c[0]) + std::fabs(f[j].c[1]) + std::fabs(f[j].c[2]);
        EXPECT_NEAR(signals[j].f(m), f[j].c[0], 1e-13 * scale) << "joint " << j << " m " << m;
        EXPECT_NEAR(signals[j].df(m), f[j].c[1], 1e-13 * scale) << "joint " << j << " m " << m;
        EXPECT_NEAR(signals[j].ddf(m), 2.0 * f[j].c[2], 1e-13 * scale)
            << "joint " << j << " m " << m;
        // The two sinks of the sweep agree to the bit.
        EXPECT_EQ(load.f(j, m), signals[j].f(m));
        EXPECT_EQ(load.ddf(j, m), signals[j].ddf(m));
        EXPECT_EQ(signals[j].a(m), act.joints[j].motor_inertia * kin.d[2](j, m) + load.f(j, m));
      }
    }
  }
}

}  // namespace
}  // namespace springtune
