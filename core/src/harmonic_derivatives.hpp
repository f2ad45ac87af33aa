// The derivatives of one harmonic of a Fourier trajectory, the basis that the trajectory's
// sampling (SampleKinematics), its evaluation at a time (EvaluateAt) and the optimiser's
// coefficient basis (CoOptimizationObjective) share. For h(t) = a cos kΩt + b sin kΩt, with
// x = a cos kΩt + b sin kΩt and its quadrature y = b cos kΩt − a sin kΩt,
//   h = x,  ḣ = kΩ y,  ḧ = −(kΩ)² x,  h⃛ = −(kΩ)³ y,  h⁗ = (kΩ)⁴ x.
// The cosine's own derivatives are those of (a, b) = (1, 0): x = cos, y = −sin; the sine's,
// of (0, 1): x = sin, y = cos.
#pragma once

namespace springtune::internal {

// The powers of one harmonic's angular rate kΩ, each from the one before.
struct HarmonicRates {
  explicit HarmonicRates(double rate) : w1(rate), w2(rate * rate), w3(w2 * rate), w4(w3 * rate) {}
  double w1, w2, w3, w4;
};

// d[r] = d^r/dt^r of the harmonic, r = 0..4, from its x and y (above).
inline void HarmonicDerivatives(double x, double y, const HarmonicRates& p, double d[5]) {
  d[0] = x;
  d[1] = p.w1 * y;
  d[2] = -(p.w2 * x);
  d[3] = -(p.w3 * y);
  d[4] = p.w4 * x;
}

}  // namespace springtune::internal
