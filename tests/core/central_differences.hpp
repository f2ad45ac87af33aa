// Eighth-order central differences, the reference the core tests hold exact derivatives to
// (style.md: every derivative checked against central differences with a stated tolerance):
//   f'(0)  = Σ_k w_k (f(kh) − f(−kh)) / h + O(h⁸ f⁽⁹⁾/630),
//   f''(0) = (w0 f(0) + Σ_k v_k (f(kh) + f(−kh))) / h² + O(h⁸ f⁽¹⁰⁾/3150),
// k = 1..4. R is what f returns: a double, an Eigen vector or matrix.
#pragma once

namespace springtune::testing {

inline constexpr double kFirst[4] = {4.0 / 5.0, -1.0 / 5.0, 4.0 / 105.0, -1.0 / 280.0};
inline constexpr double kSecond0 = -205.0 / 72.0;
inline constexpr double kSecond[4] = {8.0 / 5.0, -1.0 / 5.0, 8.0 / 315.0, -1.0 / 560.0};

template <typename R, typename F>
R FirstDerivative(const F& f, double h) {
  R d = kFirst[0] * (f(h) - f(-h));
  for (int k = 2; k <= 4; ++k) d += kFirst[k - 1] * (f(k * h) - f(-k * h));
  return d / h;
}

template <typename R, typename F>
R SecondDerivative(const F& f, double h) {
  R d = kSecond0 * f(0.0);
  for (int k = 1; k <= 4; ++k) d += kSecond[k - 1] * (f(k * h) + f(-k * h));
  return d / (h * h);
}

}  // namespace springtune::testing
