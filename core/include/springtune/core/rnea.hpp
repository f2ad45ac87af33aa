// Inverse dynamics of the robot (robot_model.hpp),
//   τ = M(q) q̈ + C(q, q̇) q̇ + g(q) + B q̇,
// by the recursive Newton–Euler algorithm in body coordinates (Featherstone, "Rigid Body
// Dynamics Algorithms", §5.3; Pinocchio's algorithm/rnea.hpp): a forward pass of each body's
// angular velocity and acceleration and of its joint origin's linear acceleration (gravity
// enters as an upward acceleration of the root, which puts it on every body at once), then a
// backward pass of the force and moment each joint transmits. τ_j is the moment about joint
// j's axis plus its viscous damping.
//
// The kernel is a template on the scalar: double, Taylor<D> (exact ḟ, f̈ along a trajectory)
// and Taylor<D, Dual<N>> (their gradients), exactly like the planar kernel of dynamics.hpp,
// which InverseDynamics uses on a planar robot because it costs a third as much; a test holds
// the two equal to rounding.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "springtune/core/dynamics.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/taylor.hpp"

namespace springtune {

// A 3-vector of any scalar: Eigen's fixed-size types would need NumTraits for Taylor and Dual.
template <typename S>
struct Vec3 {
  S x, y, z;
};

namespace rnea_detail {

template <typename S>
Vec3<S> Add(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
template <typename S>
Vec3<S> Cross(const Vec3<S>& a, const Vec3<S>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// A constant vector × a scalar vector.
template <typename S>
Vec3<S> Cross(const Eigen::Vector3d& a, const Vec3<S>& b) {
  return {a.y() * b.z - a.z() * b.y, a.z() * b.x - a.x() * b.z, a.x() * b.y - a.y() * b.x};
}
template <typename S>
Vec3<S> Cross(const Vec3<S>& a, const Eigen::Vector3d& b) {
  return {a.y * b.z() - a.z * b.y(), a.z * b.x() - a.x * b.z(), a.x * b.y() - a.y * b.x()};
}
template <typename S>
Vec3<S> Scale(double k, const Vec3<S>& v) {
  return {k * v.x, k * v.y, k * v.z};
}
template <typename S>
Vec3<S> Times(const Eigen::Matrix3d& m, const Vec3<S>& v) {
  return {m(0, 0) * v.x + m(0, 1) * v.y + m(0, 2) * v.z,
          m(1, 0) * v.x + m(1, 1) * v.y + m(1, 2) * v.z,
          m(2, 0) * v.x + m(2, 1) * v.y + m(2, 2) * v.z};
}
template <typename S>
Vec3<S> TransposeTimes(const Eigen::Matrix3d& m, const Vec3<S>& v) {
  return {m(0, 0) * v.x + m(1, 0) * v.y + m(2, 0) * v.z,
          m(0, 1) * v.x + m(1, 1) * v.y + m(2, 1) * v.z,
          m(0, 2) * v.x + m(1, 2) * v.y + m(2, 2) * v.z};
}
// Rz(φ) u and its transpose: every body frame is turned so that its joint axis is z.
template <typename S>
Vec3<S> RotateZ(const S& s, const S& c, const Vec3<S>& u) {
  return {c * u.x - s * u.y, s * u.x + c * u.y, u.z};
}
template <typename S>
Vec3<S> RotateZBack(const S& s, const S& c, const Vec3<S>& u) {
  return {c * u.x + s * u.y, c * u.y - s * u.x, u.z};
}

}  // namespace rnea_detail

// A body as the spatial kernel reads it: its frame turned by a constant rotation A_j so that
// the joint axis is z, which makes the joint's rotation a plane rotation (4 products where
// Rodrigues' formula takes 15): rotation' = A_{j-1}ᵀ rotation A_j, translation' =
// A_{j-1}ᵀ translation, com' = A_jᵀ com, inertia' = A_jᵀ inertia A_j. `identity`: rotation' is
// the identity (the common case), whose products are skipped.
struct AlignedBody {
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation, com;
  Eigen::Matrix3d inertia;
  double mass = 0.0, damping = 0.0;
  bool identity = false;
};
std::vector<AlignedBody> AlignBodies(const RobotModel& robot);

// Preallocated workspace of the Newton–Euler passes (Pinocchio's Data).
template <typename S>
struct DynamicsData {
  explicit DynamicsData(const RobotModel& robot)
      : n(robot.dof()),
        planar(robot.planar ? *robot.planar : ArmModel{}),
        aligned(AlignBodies(robot)),
        sin_q(n),
        cos_q(n),
        omega(n),
        domega(n),
        force(n),
        moment(n) {}
  int n;
  PlanarDynamicsData<S> planar;      // used when the robot is planar
  std::vector<AlignedBody> aligned;  // the spatial kernel's view of the robot
  std::vector<S> sin_q, cos_q;
  std::vector<Vec3<S>> omega, domega;  // body j's angular velocity and acceleration, body axes
  std::vector<Vec3<S>> force, moment;  // what body j takes from its joint (moment about it)
};

// The spatial kernel with the gravity and damping switch the mass matrix needs.
template <typename S>
void SpatialInverseDynamics(const RobotModel& robot, DynamicsData<S>& data, const S* q, const S* dq,
                            const S* ddq, S* tau, bool gravity_and_damping) {
  using rnea_detail::Add;
  using rnea_detail::Cross;
  using rnea_detail::RotateZ;
  using rnea_detail::RotateZBack;
  using rnea_detail::Scale;
  using rnea_detail::Times;
  using rnea_detail::TransposeTimes;
  const int n = data.n;
  const S zero = q[0] * 0.0;
  Vec3<S> w{zero, zero, zero}, dw = w;
  // The root accelerates against gravity.
  const Eigen::Vector3d up =
      gravity_and_damping ? Eigen::Vector3d(-robot.gravity) : Eigen::Vector3d::Zero();
  Vec3<S> acc{zero + S(up.x()), zero + S(up.y()), zero + S(up.z())};
  for (int j = 0; j < n; ++j) {
    const AlignedBody& b = data.aligned[j];
    SinCos(q[j], &data.sin_q[j], &data.cos_q[j]);
    const S& s = data.sin_q[j];
    const S& c = data.cos_q[j];
    // The parent's motion at this joint's origin, then in this body's axes.
    Vec3<S> a_origin = Add(acc, Add(Cross(dw, b.translation), Cross(w, Cross(w, b.translation))));
    Vec3<S> w_in = w, dw_in = dw;
    if (!b.identity) {
      w_in = TransposeTimes(b.rotation, w_in);
      dw_in = TransposeTimes(b.rotation, dw_in);
      a_origin = TransposeTimes(b.rotation, a_origin);
    }
    w_in = RotateZBack(s, c, w_in);
    dw_in = RotateZBack(s, c, dw_in);
    acc = RotateZBack(s, c, a_origin);
    // ω = ω_in + z q̇, ω̇ = ω̇_in + z q̈ + ω_in × z q̇.
    w = {w_in.x, w_in.y, w_in.z + dq[j]};
    dw = {dw_in.x + w_in.y * dq[j], dw_in.y - w_in.x * dq[j], dw_in.z + ddq[j]};
    data.omega[j] = w;
    data.domega[j] = dw;
    // Newton and Euler for the body about its centre of mass.
    const Vec3<S> a_com = Add(acc, Add(Cross(dw, b.com), Cross(w, Cross(w, b.com))));
    data.force[j] = Scale(b.mass, a_com);
    data.moment[j] = Add(Times(b.inertia, dw), Cross(w, Times(b.inertia, w)));
  }
  Vec3<S> f{zero, zero, zero}, m = f;  // what the child body takes, in this body's axes
  for (int j = n - 1; j >= 0; --j) {
    const AlignedBody& b = data.aligned[j];
    f = Add(data.force[j], f);
    m = Add(Add(data.moment[j], Cross(b.com, data.force[j])), m);
    S t = m.z;
    if (gravity_and_damping) t = t + b.damping * dq[j];
    tau[j] = t;
    // Into the parent's axes: the moment about the parent's origin picks up r × f.
    Vec3<S> f_parent = RotateZ(data.sin_q[j], data.cos_q[j], f);
    Vec3<S> m_parent = RotateZ(data.sin_q[j], data.cos_q[j], m);
    if (!b.identity) {
      f_parent = Times(b.rotation, f_parent);
      m_parent = Times(b.rotation, m_parent);
    }
    m = Add(m_parent, Cross(b.translation, f_parent));
    f = f_parent;
  }
}

// tau[j] = τ_j(q, q̇, q̈). Arrays of robot.dof() entries; data must come from the same robot.
template <typename S>
void InverseDynamics(const RobotModel& robot, DynamicsData<S>& data, const S* q, const S* dq,
                     const S* ddq, S* tau) {
  if (robot.planar) {
    PlanarInverseDynamics(*robot.planar, data.planar, q, dq, ddq, tau);
  } else {
    SpatialInverseDynamics(robot, data, q, dq, ddq, tau, true);
  }
}

// A planar arm passed here would be converted to a RobotModel on every call: convert once.
template <typename S>
void InverseDynamics(const ArmModel&, DynamicsData<S>&, const S*, const S*, const S*, S*) = delete;

// M(q), n × n symmetric positive definite for a chain with mass (unit accelerations through
// the kernel without gravity and damping).
Eigen::MatrixXd MassMatrix(const RobotModel& robot, const Eigen::VectorXd& q);

// τ(q, q̇, 0): Coriolis, centrifugal, gravity and damping.
Eigen::VectorXd BiasForces(const RobotModel& robot, const Eigen::VectorXd& q,
                           const Eigen::VectorXd& dq);

// q̈ = M(q)⁻¹ (τ − τ(q, q̇, 0)) (the simulated arm's forward dynamics).
Eigen::VectorXd ForwardDynamics(const RobotModel& robot, const Eigen::VectorXd& q,
                                const Eigen::VectorXd& dq, const Eigen::VectorXd& tau);

}  // namespace springtune
