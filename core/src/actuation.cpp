// The load along a trajectory and the motor's torque, speed and angle (actuation.hpp).
#include "springtune/core/actuation.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "springtune/core/lanes.hpp"
#include "springtune/core/rnea.hpp"
#include "springtune/core/taylor.hpp"

namespace springtune {

namespace {

constexpr int kLanes = Lanes::kWidth;
static_assert(WideLanes::kWidth == kLanes);

// One joint's derivative r at samples m0 … m0 + 3 of the grid; past the grid's end the last
// sample is repeated.
template <typename L>
L Gather(const Kinematics::Samples& d, int joint, int m0) {
  const int last = static_cast<int>(d.cols()) - 1;
  L out;
  if (m0 + kLanes - 1 <= last) {
    out.Load(d.row(joint).data() + m0);
    return out;
  }
  for (int l = 0; l < kLanes; ++l) out.Set(l, d(joint, std::min(m0 + l, last)));
  return out;
}

// f, ḟ, f̈ of every joint at every sample, handed over four samples at a time:
// store(joint, m0, count, f, ḟ, f̈) with arrays of the values at samples m0 … m0 + count − 1.
// Second-order Taylor series in s around each grid time: q(t+s) = q + q̇ s + q̈ s²/2, and so on
// one order up for q̇ and q̈; the result's coefficients are f, ḟ, f̈/2. Four samples at a time
// in the lane layout L (lanes.hpp).
template <typename L, typename Store>
[[gnu::always_inline]] inline void SweepLoadIn(const RobotModel& model, const Kinematics& kin,
                                               Store& store) {
  using Series = Taylor<2, L>;
  const int n = model.dof();
  const int M = kin.samples();
  // A planar robot goes to its kernel directly, as InverseDynamics would, without the spatial
  // kernel's workspace.
  std::optional<PlanarDynamicsData<Series>> planar;
  std::optional<DynamicsData<Series>> spatial;
  if (model.planar) {
    planar.emplace(*model.planar);
  } else {
    spatial.emplace(model);
  }
  std::vector<Series> series(4 * static_cast<std::size_t>(n));
  Series* q = series.data();
  Series* dq = q + n;
  Series* ddq = dq + n;
  Series* f = ddq + n;
  for (int m0 = 0; m0 < M; m0 += kLanes) {
    for (int j = 0; j < n; ++j) {
      L d[5];  // q and its four derivatives at the block's samples, each read once
      for (int r = 0; r < 5; ++r) d[r] = Gather<L>(kin.d[r], j, m0);
      q[j].c = {d[0], d[1], 0.5 * d[2]};
      dq[j].c = {d[1], d[2], 0.5 * d[3]};
      ddq[j].c = {d[2], d[3], 0.5 * d[4]};
    }
    if (planar) {
      PlanarInverseDynamics(*model.planar, *planar, q, dq, ddq, f);
    } else {
      InverseDynamics(model, *spatial, q, dq, ddq, f);
    }
    const int count = std::min(kLanes, M - m0);
    for (int j = 0; j < n; ++j) {
      double value[kLanes], rate[kLanes], curvature[kLanes];
      f[j].c[0].Store(value);
      f[j].c[1].Store(rate);
      (2.0 * f[j].c[2]).Store(curvature);
      store(j, m0, count, value, rate, curvature);
    }
  }
}

// The sweep compiled twice, and chosen by the processor: for AVX2 each lane operation is one
// 32-byte instruction instead of two 16-byte ones (bench_stiffness, Table II J2 at 256
// samples: 17 µs against 22). Everything below is inlined (flatten), so no vector crosses a
// call between the two instruction sets. AVX2 without FMA: the same IEEE operations as the
// baseline, so both give the same bits.
template <typename Store>
[[gnu::flatten]] __attribute__((target("avx2"))) void SweepLoadAvx2(const RobotModel& model,
                                                                    const Kinematics& kin,
                                                                    Store& store) {
  SweepLoadIn<WideLanes>(model, kin, store);
}
template <typename Store>
[[gnu::flatten]] void SweepLoadBaseline(const RobotModel& model, const Kinematics& kin,
                                        Store& store) {
  SweepLoadIn<Lanes>(model, kin, store);
}
template <typename Store>
void SweepLoad(const RobotModel& model, const Kinematics& kin, Store&& store) {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) {
    SweepLoadAvx2(model, kin, store);
  } else {
    SweepLoadBaseline(model, kin, store);
  }
}

void CheckDof(const RobotModel& model, const Kinematics& kin) {
  if (kin.dof() != model.dof()) {
    throw std::invalid_argument("ComputeLoad: expected kinematics of " +
                                std::to_string(model.dof()) + " joints, got " +
                                std::to_string(kin.dof()));
  }
}

}  // namespace

LoadProfile ComputeLoad(const RobotModel& model, const Kinematics& kin) {
  CheckDof(model, kin);
  const int n = model.dof();
  const int M = kin.samples();
  LoadProfile load;
  load.f.resize(n, M);
  load.df.resize(n, M);
  load.ddf.resize(n, M);
  SweepLoad(
      model, kin,
      [&load](int j, int m0, int count, const double* f, const double* df, const double* ddf) {
        for (int l = 0; l < count; ++l) {
          load.f(j, m0 + l) = f[l];
          load.df(j, m0 + l) = df[l];
          load.ddf(j, m0 + l) = ddf[l];
        }
      });
  return load;
}

namespace {

// The signals of one joint but its load, which the caller fills in.
JointSignals KinematicSignals(const Kinematics& kin, int joint, double motor_inertia) {
  JointSignals s;
  s.period = kin.period;
  s.weight = kin.period / kin.samples();
  s.motor_inertia = motor_inertia;
  s.q = kin.d[0].row(joint).transpose();
  s.dq = kin.d[1].row(joint).transpose();
  s.ddq = kin.d[2].row(joint).transpose();
  return s;
}

void CombineLoad(JointSignals* s) {
  s->a = s->motor_inertia * s->ddq + s->f;
  s->b = s->motor_inertia * s->ddf;
}

}  // namespace

JointSignals ExtractJoint(const Kinematics& kin, const LoadProfile& load, int joint,
                          double motor_inertia) {
  JointSignals s = KinematicSignals(kin, joint, motor_inertia);
  s.f = load.f.row(joint).transpose();
  s.df = load.df.row(joint).transpose();
  s.ddf = load.ddf.row(joint).transpose();
  CombineLoad(&s);
  return s;
}

std::vector<JointSignals> ComputeJointSignals(const RobotModel& model, const Actuation& actuation,
                                              const FourierTrajectory& trajectory, int samples) {
  if (trajectory.dof() != model.dof() || static_cast<int>(actuation.joints.size()) != model.dof()) {
    throw std::invalid_argument("ComputeJointSignals: arm has " + std::to_string(model.dof()) +
                                " links, trajectory " + std::to_string(trajectory.dof()) +
                                " joints, actuation " + std::to_string(actuation.joints.size()));
  }
  if (samples < 1) throw std::invalid_argument("ComputeJointSignals: samples must be >= 1");
  const Kinematics kin = SampleKinematics(trajectory, samples);
  std::vector<JointSignals> out;
  out.reserve(model.dof());
  for (int j = 0; j < model.dof(); ++j) {
    out.push_back(KinematicSignals(kin, j, actuation.joints[j].motor_inertia));
    out.back().f.resize(samples);
    out.back().df.resize(samples);
    out.back().ddf.resize(samples);
  }
  // The load goes straight into each joint's signals (no joints × M profile to copy from).
  const auto bytes = [](int count) { return sizeof(double) * static_cast<std::size_t>(count); };
  SweepLoad(model, kin,
            [&out, &bytes](int j, int m0, int count, const double* f, const double* df,
                           const double* ddf) {
              std::memcpy(out[j].f.data() + m0, f, bytes(count));
              std::memcpy(out[j].df.data() + m0, df, bytes(count));
              std::memcpy(out[j].ddf.data() + m0, ddf, bytes(count));
            });
  for (JointSignals& s : out) CombineLoad(&s);
  return out;
}

void MotorMotion(const JointSignals& s, ActuatorType type, const SpringSetting& spring,
                 Eigen::VectorXd* tau, Eigen::VectorXd* omega, Eigen::VectorXd* theta) {
  const bool sea_spring = type == ActuatorType::kSea && std::isfinite(spring.stiffness);
  const bool pea_spring = type == ActuatorType::kPea && spring.stiffness != 0.0;
  if (sea_spring) {
    const double u = 1.0 / spring.stiffness;
    if (tau) *tau = s.a + u * s.b;
    if (omega) *omega = s.dq + u * s.df;
    if (theta) *theta = s.q + u * s.f;
    return;
  }
  if (pea_spring) {
    if (tau) *tau = s.a + spring.stiffness * (s.q.array() - spring.preload).matrix();
  } else if (tau) {
    *tau = s.a;
  }
  if (omega) *omega = s.dq;
  if (theta) *theta = s.q;
}

}  // namespace springtune
