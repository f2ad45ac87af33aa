// One-dimensional root finding and minimisation by the derivative, shared by the JT optimum of
// a given trajectory (optimal_spring.cpp) and the smoothed JT inside the co-optimisation.
// Private to core. Written here because the problems are tiny and need exact control of the
// bracket (Boost.Math has TOMS 748, but core depends on Eigen and Ipopt only).
#pragma once

#include <algorithm>
#include <cmath>

namespace springtune::internal {

// A zero of a continuous f on [a, b] where f(a) < 0 < f(b): the Illinois variant of regula
// falsi, which converges superlinearly and never leaves the bracket.
template <typename F>
double BracketedRoot(F f, double a, double b, double fa, double fb) {
  int side = 0;
  for (int it = 0; it < 200; ++it) {
    // Where the secant rounds onto an end, the zero lies within rounding of that end: step
    // just inside it (Brent's minimum step), which closes the bracket at once; bisecting the
    // whole bracket down instead took some 25 more evaluations of an accurate-JT slope.
    const double min_step = 2e-16 * std::max(std::fabs(a), std::fabs(b));
    const double mid = 0.5 * (a + b);
    double c = (a * fb - b * fa) / (fb - fa);
    if (std::isnan(c)) {
      c = mid;
    } else if (c <= a) {
      c = std::min(a + min_step, mid);
    } else if (c >= b) {
      c = std::max(b - min_step, mid);
    }
    if (!(c > a && c < b)) c = mid;  // a bracket of a few ulps
    const double fc = f(c);
    if (fc == 0.0) return c;
    if ((fc < 0.0) == (fa < 0.0)) {
      a = c;
      fa = fc;
      if (side == -1) fb *= 0.5;
      side = -1;
    } else {
      b = c;
      fb = fc;
      if (side == 1) fa *= 0.5;
      side = 1;
    }
    if (b - a <= 4e-16 * std::max(std::fabs(a), std::fabs(b))) break;
  }
  return 0.5 * (a + b);
}

// The minimiser over [a, b] of a function whose derivative df is increasing (locally convex):
// an end where the derivative does not change sign, else the derivative's zero. Minimising by
// the derivative locates the point to rounding, where values alone stop at sqrt(ε).
template <typename F>
double MinimizeByDerivative(F df, double a, double b) {
  const double da = df(a);
  if (da >= 0.0) return a;
  const double db = df(b);
  if (db <= 0.0) return b;
  return BracketedRoot(df, a, b, da, db);
}

// The same, starting from a good guess x0 in [lo, hi]: the bracket grows geometrically from
// 0.1 % of x0 (or of the interval) toward the side the derivative points to, so a polish
// from a nearby start costs a handful of derivative evaluations.
template <typename F>
double MinimizeNear(F df, double x0, double lo, double hi) {
  const double d0 = df(x0);
  if (d0 == 0.0) return x0;
  double step = 1e-3 * (x0 > 0.0 ? x0 : (hi - lo));
  for (int it = 0; it < 60; ++it) {
    const double x = d0 > 0.0 ? std::max(lo, x0 - step) : std::min(hi, x0 + step);
    const double dx = df(x);
    if (d0 > 0.0 && dx < 0.0) return BracketedRoot(df, x, x0, dx, d0);
    if (d0 < 0.0 && dx > 0.0) return BracketedRoot(df, x0, x, d0, dx);
    if (x == lo || x == hi) return x;  // monotone up to the bound: the bound is the minimum
    step *= 8.0;
  }
  return x0;
}

}  // namespace springtune::internal
