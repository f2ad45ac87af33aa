// Forward-mode dual numbers with N directional derivatives: v + Σ d_i ε_i. Nested inside
// Taylor<2, Dual<N>> they give the exact derivatives of f, ḟ, f̈ with respect to q and its time
// derivatives at a sample, the chain-rule link between the co-optimisation's objective and the
// trajectory coefficients (issue 3). Hand-written: Eigen's AutoDiffScalar allocates for a
// dynamic number of directions and is slower for this fixed, small N.
#pragma once

#include <array>
#include <cmath>

namespace springtune {

template <int N>
struct Dual {
  double v = 0.0;
  std::array<double, N> d{};

  Dual() = default;
  Dual(double value) : v(value) {}  // NOLINT(google-explicit-constructor): a constant

  Dual& operator+=(const Dual& o) {
    v += o.v;
    for (int i = 0; i < N; ++i) d[i] += o.d[i];
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    v -= o.v;
    for (int i = 0; i < N; ++i) d[i] -= o.d[i];
    return *this;
  }
  Dual& operator*=(const Dual& o) {
    for (int i = 0; i < N; ++i) d[i] = d[i] * o.v + v * o.d[i];
    v *= o.v;
    return *this;
  }
};

template <int N>
Dual<N> operator+(Dual<N> a, const Dual<N>& b) {
  return a += b;
}
template <int N>
Dual<N> operator-(Dual<N> a, const Dual<N>& b) {
  return a -= b;
}
template <int N>
Dual<N> operator-(Dual<N> a) {
  a.v = -a.v;
  for (double& x : a.d) x = -x;
  return a;
}
template <int N>
Dual<N> operator*(Dual<N> a, const Dual<N>& b) {
  return a *= b;
}
template <int N>
Dual<N> operator*(Dual<N> a, double s) {
  a.v *= s;
  for (double& x : a.d) x *= s;
  return a;
}
template <int N>
Dual<N> operator*(double s, Dual<N> a) {
  return a * s;
}

template <int N>
Dual<N> sin(const Dual<N>& x) {
  Dual<N> r(std::sin(x.v));
  const double c = std::cos(x.v);
  for (int i = 0; i < N; ++i) r.d[i] = c * x.d[i];
  return r;
}

template <int N>
Dual<N> cos(const Dual<N>& x) {
  Dual<N> r(std::cos(x.v));
  const double s = -std::sin(x.v);
  for (int i = 0; i < N; ++i) r.d[i] = s * x.d[i];
  return r;
}

}  // namespace springtune
