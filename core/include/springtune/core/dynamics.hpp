// Inverse dynamics of the planar serial arm (physics.md §1),
//   f(q, q̇, q̈) = M(q) q̈ + C(q, q̇) q̇ + D q̇ + g(q),
// by the recursive Newton–Euler algorithm written for the plane: a forward pass of link
// velocities and accelerations (gravity enters as an upward acceleration of the base), a
// backward pass of joint forces and moments. The kernel is a template on the scalar so the
// same code runs on double and on Taylor<D> (exact ḟ, f̈ along a trajectory), and on dual
// numbers for gradients. Kinematics: forward, and closed-form inverse for two links.
#pragma once

#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/taylor.hpp"

namespace springtune {

// Preallocated workspace of the Newton–Euler passes (Pinocchio's Data).
// The six arrays share one allocation (a stiffness solve builds this workspace every time;
// its allocations were measurable there); the pointers into it make the workspace uncopyable.
template <typename S>
struct PlanarDynamicsData {
  explicit PlanarDynamicsData(const ArmModel& model)
      : n(model.dof()),
        storage(6 * static_cast<std::size_t>(n)),
        sin_phi(storage.data()),
        cos_phi(sin_phi + n),
        omega(cos_phi + n),
        alpha(omega + n),
        acx(alpha + n),
        acy(acx + n) {}
  PlanarDynamicsData(const PlanarDynamicsData&) = delete;
  PlanarDynamicsData& operator=(const PlanarDynamicsData&) = delete;
  int n;
  std::vector<S> storage;
  S* sin_phi;  // sin and cos of the absolute link angle φ_j = Σ_{i<=j} q_i
  S* cos_phi;
  S* omega;  // absolute angular velocity and acceleration of link j
  S* alpha;
  S* acx;  // acceleration of link j's centre of mass
  S* acy;
};

// tau[j] = f_j(q, dq, ddq). Arrays of model.dof() entries; data must come from the same model.
// The fast path of InverseDynamics (rnea.hpp) for a planar robot; always inlined: the callers
// run it once per sample, and an out-of-line call beside the spatial kernel measured 10 %
// slower (bench_stiffness, 256 samples: 38.5 -> 42.2 µs, with SinCos inlined too: 39.1).
template <typename S>
[[gnu::always_inline]] inline void PlanarInverseDynamics(const ArmModel& model,
                                                         PlanarDynamicsData<S>& data, const S* q,
                                                         const S* dq, const S* ddq, S* tau) {
  using std::cos;
  using std::sin;
  const int n = data.n;
  // Forward pass. (ax, ay): acceleration of the current joint's origin; the base accelerates
  // upward at g, which puts gravity on every link at once.
  S phi = q[0] * 0.0;
  S w = phi;
  S al = phi;
  S ax = phi;
  S ay = phi + S(model.gravity());
  for (int j = 0; j < n; ++j) {
    const Link& link = model.links[j];
    phi = phi + q[j];
    w = w + dq[j];
    al = al + ddq[j];
    SinCos(phi, &data.sin_phi[j], &data.cos_phi[j]);
    const S& s = data.sin_phi[j];
    const S& c = data.cos_phi[j];
    data.omega[j] = w;
    data.alpha[j] = al;
    const S w2 = w * w;
    // a_point = a_joint + α ẑ × r − ω² r, with r = r (cos φ, sin φ).
    const S tx = al * s + w2 * c;  // −(α ẑ × e − ω² e)_x with e the unit link direction
    const S ty = w2 * s - al * c;
    data.acx[j] = ax - link.com * tx;
    data.acy[j] = ay - link.com * ty;
    ax = ax - link.length * tx;
    ay = ay - link.length * ty;
  }
  // Backward pass. (fx, fy): force the next link's joint takes from link j (F_{j+1}); m: the
  // moment about joint j+1 passed down the chain.
  S fx = phi * 0.0;
  S fy = fx;
  S m = fx;
  for (int j = n - 1; j >= 0; --j) {
    const Link& link = model.links[j];
    const S& s = data.sin_phi[j];
    const S& c = data.cos_phi[j];
    const S mx = link.mass * data.acx[j];
    const S my = link.mass * data.acy[j];
    // Moment about joint j: I α + r_c × (m a_c) + r_l × F_{j+1} + n_{j+1}; both lever arms
    // lie along the link, so the two cross products share one (two series products, not four).
    const S lever_y = link.com * my + link.length * fy;
    const S lever_x = link.com * mx + link.length * fx;
    m = link.inertia * data.alpha[j] + (c * lever_y - s * lever_x) + m;
    fx = fx + mx;
    fy = fy + my;
    tau[j] = m + link.damping * dq[j];
  }
}

// End-effector position p(q) = Σ_j l_j (cos Σ_{i<=j} q_i, sin Σ_{i<=j} q_i) (physics.md §1;
// TipPosition of kinematics.hpp is the general form).
std::array<double, 2> ForwardKinematics(const ArmModel& model, const double* q);

enum class Elbow { kUp, kDown };

// Closed-form inverse kinematics of a two-link arm. "up": the elbow lies on the +y side of the
// line from the base through the point (both of the paper's pick-and-place configurations are
// elbow-up); for a point on the y axis, "up" is the configuration with q2 < 0. Returns false
// when the point is out of reach (|p| > l1 + l2 or < |l1 − l2|).
bool InverseKinematics2(const ArmModel& model, const std::array<double, 2>& point, Elbow elbow,
                        std::array<double, 2>* q);

}  // namespace springtune
