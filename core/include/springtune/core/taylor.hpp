// A truncated Taylor polynomial x(t0 + s) = Σ_{i<=D} c_i s^i, with the arithmetic and the
// sin/cos the arm dynamics needs. Running the inverse dynamics on it with q, q̇, q̈ given as
// series in s yields f, ḟ and f̈/2 as the coefficients of the result: exact time derivatives
// along the trajectory, never finite differences (issue 2, physics.md §2: f̈ needs q⁗).
// Hand-written rather than Eigen's AutoDiffScalar because that one carries first derivatives
// only; ceres::Jet likewise. This is the classic univariate Taylor arithmetic (Griewank &
// Walther, "Evaluating Derivatives", ch. 13).
#pragma once

#include <array>
#include <cmath>
#include <type_traits>

namespace springtune {

// S is the coefficient type: double, or a dual number when gradients of f, ḟ, f̈ with respect
// to the trajectory are wanted (the co-optimisation of issue 3).
template <int D, typename S = double>
struct Taylor {
  std::array<S, D + 1> c{};

  Taylor() = default;
  // A constant (from a double or from the coefficient type).
  template <typename V, typename = std::enable_if_t<std::is_constructible_v<S, V>>>
  Taylor(const V& value) {  // NOLINT(google-explicit-constructor)
    c[0] = S(value);
  }

  Taylor& operator+=(const Taylor& o) {
    for (int i = 0; i <= D; ++i) c[i] += o.c[i];
    return *this;
  }
  Taylor& operator-=(const Taylor& o) {
    for (int i = 0; i <= D; ++i) c[i] -= o.c[i];
    return *this;
  }
  Taylor& operator*=(const S& s) {
    for (int i = 0; i <= D; ++i) c[i] *= s;
    return *this;
  }
};

template <int D, typename S>
Taylor<D, S> operator+(Taylor<D, S> a, const Taylor<D, S>& b) {
  return a += b;
}
template <int D, typename S>
Taylor<D, S> operator-(Taylor<D, S> a, const Taylor<D, S>& b) {
  return a -= b;
}
template <int D, typename S>
Taylor<D, S> operator-(Taylor<D, S> a) {
  return a *= S(-1.0);
}
// By a constant: each coefficient scaled (for a dual coefficient, its derivatives too; no
// product with a dual whose derivatives are zero).
template <int D, typename S>
Taylor<D, S> operator*(Taylor<D, S> a, double s) {
  for (int i = 0; i <= D; ++i) a.c[i] = a.c[i] * s;
  return a;
}
template <int D, typename S>
Taylor<D, S> operator*(double s, Taylor<D, S> a) {
  return a * s;
}

template <int D, typename S>
Taylor<D, S> operator*(const Taylor<D, S>& a, const Taylor<D, S>& b) {
  Taylor<D, S> r;
  for (int i = 0; i <= D; ++i) {
    S sum = a.c[0] * b.c[i];
    for (int j = 1; j <= i; ++j) sum += a.c[j] * b.c[i - j];
    r.c[i] = sum;
  }
  return r;
}

// The constant term's sin and cos: libm's for double and dual coefficients (inlined, the two
// calls fuse into one sincos); Lanes has its own vectorised SinCos, which overload resolution
// prefers to this template.
template <typename S>
[[gnu::always_inline]] inline void SinCos(const S& x, S* s, S* c) {
  using std::cos;
  using std::sin;
  *s = sin(x);
  *c = cos(x);
}

// sin and cos together: k s_k = Σ_j j x_j c_{k−j},  k c_k = −Σ_j j x_j s_{k−j}.
// Always inlined: the Newton–Euler kernels call it once per joint and sample.
template <int D, typename S>
[[gnu::always_inline]] inline void SinCos(const Taylor<D, S>& x, Taylor<D, S>* s, Taylor<D, S>* c) {
  SinCos(x.c[0], &s->c[0], &c->c[0]);
  for (int k = 1; k <= D; ++k) {
    S ds = x.c[1] * c->c[k - 1];
    S dc = -(x.c[1] * s->c[k - 1]);
    for (int j = 2; j <= k; ++j) {
      ds += (double(j) * x.c[j]) * c->c[k - j];
      dc -= (double(j) * x.c[j]) * s->c[k - j];
    }
    s->c[k] = ds * (1.0 / k);
    c->c[k] = dc * (1.0 / k);
  }
}

}  // namespace springtune
