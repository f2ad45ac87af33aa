// Four doubles computed side by side: the coefficient type of Taylor<2, Lanes> when the load
// along a trajectory is evaluated for four samples at once (ComputeLoad), so that the
// Newton–Euler kernels, written once for any scalar, run two SSE2 operations where they ran
// four scalar ones. Hand-written on GCC's vector extension (two 16-byte halves: 32-byte vectors
// would change the calling convention without AVX, which this portable build does not assume);
// sin and cos go lane by lane through libm, as the scalar path does, so the results are the
// same to the last bit.
#pragma once

#include <cmath>

namespace springtune {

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
};

inline Lanes operator+(Lanes a, const Lanes& b) { return a += b; }
inline Lanes operator-(Lanes a, const Lanes& b) { return a -= b; }
inline Lanes operator*(Lanes a, const Lanes& b) { return a *= b; }
inline Lanes operator-(const Lanes& a) {
  Lanes r;
  r.lo = -a.lo;
  r.hi = -a.hi;
  return r;
}
inline Lanes operator*(Lanes a, double s) { return a *= Lanes(s); }
inline Lanes operator*(double s, Lanes a) { return a *= Lanes(s); }

inline Lanes sin(const Lanes& x) {
  Lanes r;
  for (int i = 0; i < Lanes::kWidth; ++i) r.Set(i, std::sin(x[i]));
  return r;
}
inline Lanes cos(const Lanes& x) {
  Lanes r;
  for (int i = 0; i < Lanes::kWidth; ++i) r.Set(i, std::cos(x[i]));
  return r;
}

}  // namespace springtune
