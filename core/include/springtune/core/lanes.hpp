// Four doubles computed side by side: the coefficient type of Taylor<2, ·> when the load along
// a trajectory is evaluated for four samples at once (actuation.cpp), so that the Newton–Euler
// kernels, written once for any scalar, run vector operations where they ran scalar ones.
// Hand-written on GCC's vector extension, in two layouts with the same interface:
//  - Lanes, two 16-byte halves: two SSE2 operations each, for the baseline x86-64 (a 32-byte
//    vector split by GCC itself spilled to the stack and ran 20 % slower than this layout);
//  - WideLanes, one 32-byte vector: one AVX2 operation each, for code compiled for AVX2
//    (actuation.cpp picks the layout when the program loads).
// Both are structs of 32 bytes, passed in memory by either instruction set.
//
// sin and cos are computed a vector at a time as well (one SinCos per joint and sample was a
// quarter of the Table II stiffness solve through libm's scalar sincos). They are fdlibm's
// kernels (the minimax polynomials of glibc's and musl's __kernel_sin/__kernel_cos on
// [−π/4, π/4]) after a Cody–Waite reduction by π/2 in three parts; tests/core/lanes_test.cpp
// holds them within 2 ulp of libm for |x| ≤ kFastTrigBound. A vector with a larger or
// non-finite argument goes to libm lane by lane. Written here rather than taken from glibc's
// libmvec because libmvec is reachable only through -ffast-math's auto-vectorisation, which the
// rest of the numerics must not get. Without FMA both layouts perform the same IEEE operations
// in the same order, so they give the same bits.
#pragma once

#include <cmath>
#include <type_traits>

namespace springtune {

namespace lanes_detail {

// Beyond this the three-part reduction loses digits (fdlibm's medium range is 2^19·π/2).
constexpr double kFastTrigBound = 1.0e5;

// Vectors are passed by reference: a 32-byte vector's by-value ABI differs with and without AVX.
template <typename V>
[[gnu::always_inline]] inline void Poly(const V& z, double c0, double c1, double c2, double c3,
                                        double c4, double c5, V* out) {
  *out = c0 + z * (c1 + z * (c2 + z * (c3 + z * (c4 + z * c5))));
}

// sin x and cos x of every lane of the vector x, |x| ≤ kFastTrigBound.
template <typename V>
[[gnu::always_inline]] inline void FastSinCos(const V& x, V* sin_x, V* cos_x) {
  using Bits = decltype(x < x);  // the signed 64-bit integer vector of V's size
  constexpr double kTwoOverPi = 6.36619772367581382433e-01;
  constexpr double kRound = 6755399441055744.0;  // 1.5·2^52: adding it rounds to an integer
  // π/2 = kPio2a + kPio2b + kPio2c, the first two of 33 bits so that n·kPio2a, n·kPio2b are
  // exact for |n| < 2^20 (fdlibm's pio2_1, pio2_2, pio2_3).
  constexpr double kPio2a = 1.57079632673412561417e+00;
  constexpr double kPio2b = 6.07710050630396597660e-11;
  constexpr double kPio2c = 2.02226624871116645580e-21;
  const V shifted = x * kTwoOverPi + kRound;
  const V n = shifted - kRound;
  Bits quadrant;
  __builtin_memcpy(&quadrant, &shifted, sizeof quadrant);  // n's low bits sit in the mantissa
  quadrant &= 3;
  const V r = ((x - n * kPio2a) - n * kPio2b) - n * kPio2c;
  const V z = r * r;
  // fdlibm __kernel_sin: r + r·z·(S1 + z·(S2 + … + z·S6)).
  V sr, cr;
  Poly(z, 8.33333333332248946124e-03, -1.98412698298579493134e-04, 2.75573137070700676789e-06,
       -2.50507602534068634195e-08, 1.58969099521155010221e-10, 0.0, &sr);
  const V s = r + (z * r) * (-1.66666666666666324348e-01 + z * sr);
  // fdlibm __kernel_cos: 1 − z/2 + z²·(C1 + … + z^5·C6), with 1 − z/2 split for accuracy.
  Poly(z, 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
       -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11, &cr);
  const V hz = 0.5 * z;
  const V w = 1.0 - hz;
  const V c = w + (((1.0 - w) - hz) + z * (z * cr));
  // Quadrant k: sin x = (s, c, −s, −c)[k], cos x = (c, −s, −c, s)[k]; chosen with masks and
  // the sign bit, as GCC compiles a vector ?: to scalar branches.
  Bits sb, cb;
  __builtin_memcpy(&sb, &s, sizeof sb);
  __builtin_memcpy(&cb, &c, sizeof cb);
  const Bits odd = -(quadrant & 1);  // all ones in an odd quadrant
  const Bits sin_bits = ((cb & odd) | (sb & ~odd)) ^ ((quadrant & 2) << 62);
  const Bits cos_bits = ((sb & odd) | (cb & ~odd)) ^ (((quadrant + 1) & 2) << 62);
  __builtin_memcpy(sin_x, &sin_bits, sizeof sin_bits);
  __builtin_memcpy(cos_x, &cos_bits, sizeof cos_bits);
}

// sin and cos of a vector: the fast kernel when every lane is in its range, else libm.
template <typename V>
[[gnu::always_inline]] inline void VectorSinCos(const V& x, V* sin_x, V* cos_x) {
  constexpr int kSize = sizeof(V) / sizeof(double);
  const auto in_range = (x <= kFastTrigBound) & (x >= -kFastTrigBound);  // false for NaN
  bool all = true;
  for (int i = 0; i < kSize; ++i) all = all && in_range[i] != 0;
  if (__builtin_expect(all, 1)) {
    FastSinCos(x, sin_x, cos_x);
    return;
  }
  for (int i = 0; i < kSize; ++i) {
    (*sin_x)[i] = std::sin(x[i]);
    (*cos_x)[i] = std::cos(x[i]);
  }
}

}  // namespace lanes_detail

// The baseline layout: two 16-byte halves.
struct Lanes {
  static constexpr int kWidth = 4;
  using Half = double __attribute__((vector_size(16)));
  Half lo{}, hi{};

  Lanes() = default;
  Lanes(double x) : lo{x, x}, hi{x, x} {}  // NOLINT(google-explicit-constructor): a constant

  double operator[](int i) const { return i < 2 ? lo[i] : hi[i - 2]; }
  void Set(int i, double x) {
    if (i < 2) {
      lo[i] = x;
    } else {
      hi[i - 2] = x;
    }
  }
  void Load(const double* in) {  // four consecutive doubles
    __builtin_memcpy(&lo, in, sizeof lo);
    __builtin_memcpy(&hi, in + 2, sizeof hi);
  }
  void Store(double* out) const {
    __builtin_memcpy(out, &lo, sizeof lo);
    __builtin_memcpy(out + 2, &hi, sizeof hi);
  }

  Lanes& operator+=(const Lanes& o) {
    lo += o.lo;
    hi += o.hi;
    return *this;
  }
  Lanes& operator-=(const Lanes& o) {
    lo -= o.lo;
    hi -= o.hi;
    return *this;
  }
  Lanes& operator*=(const Lanes& o) {
    lo *= o.lo;
    hi *= o.hi;
    return *this;
  }
  Lanes operator-() const {
    Lanes r;
    r.lo = -lo;
    r.hi = -hi;
    return r;
  }
  friend void SinCos(const Lanes& x, Lanes* sin_x, Lanes* cos_x) {
    lanes_detail::VectorSinCos(x.lo, &sin_x->lo, &cos_x->lo);
    lanes_detail::VectorSinCos(x.hi, &sin_x->hi, &cos_x->hi);
  }
};

// The AVX2 layout: one 32-byte vector (aligned explicitly: GCC aligns the vector type to 32
// only where AVX is on, and code of both instruction sets must agree).
struct alignas(32) WideLanes {
  static constexpr int kWidth = 4;
  using Vector = double __attribute__((vector_size(32)));
  Vector v{};

  WideLanes() = default;
  WideLanes(double x) : v{x, x, x, x} {}  // NOLINT(google-explicit-constructor): a constant

  double operator[](int i) const { return v[i]; }
  void Set(int i, double x) { v[i] = x; }
  void Load(const double* in) { __builtin_memcpy(&v, in, sizeof v); }  // four consecutive
  void Store(double* out) const { __builtin_memcpy(out, &v, sizeof v); }

  WideLanes& operator+=(const WideLanes& o) {
    v += o.v;
    return *this;
  }
  WideLanes& operator-=(const WideLanes& o) {
    v -= o.v;
    return *this;
  }
  WideLanes& operator*=(const WideLanes& o) {
    v *= o.v;
    return *this;
  }
  WideLanes operator-() const {
    WideLanes r;
    r.v = -v;
    return r;
  }
  friend void SinCos(const WideLanes& x, WideLanes* sin_x, WideLanes* cos_x) {
    lanes_detail::VectorSinCos(x.v, &sin_x->v, &cos_x->v);
  }
};

// The arithmetic both layouts share, and the sin and cos the scalar kernels call.
template <typename L>
using IfLanes = std::enable_if_t<std::is_same_v<L, Lanes> || std::is_same_v<L, WideLanes>, L>;

template <typename L>
IfLanes<L> operator+(L a, const L& b) {
  return a += b;
}
template <typename L>
IfLanes<L> operator-(L a, const L& b) {
  return a -= b;
}
template <typename L>
IfLanes<L> operator*(L a, const L& b) {
  return a *= b;
}
template <typename L>
IfLanes<L> operator*(L a, double s) {
  return a *= L(s);
}
template <typename L>
IfLanes<L> operator*(double s, L a) {
  return a *= L(s);
}
template <typename L>
IfLanes<L> sin(const L& x) {
  L s, c;
  SinCos(x, &s, &c);
  return s;
}
template <typename L>
IfLanes<L> cos(const L& x) {
  L s, c;
  SinCos(x, &s, &c);
  return c;
}

}  // namespace springtune
