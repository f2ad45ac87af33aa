// The optimal spring of one joint for a given trajectory (physics.md §4, paper §IV), always
// inside its bounds and exact at them:
//   SEA J2  convex quadratic in u = 1/K: closed form, clamped to [1/K_max, 1/K_min].
//   SEA J1  quartic in u: the minimum over the interval is at an end or a real root of the cubic.
//   PEA J1, J2  convex quadratics in (K, p = K q_e) over the polygon K_min <= K <= K_max,
//           K q_e,min <= p <= K q_e,max: the interior stationary point if feasible, else the best
//           point of the edges — exact, no penalties.
//   SEA JT  on the sample grid, piecewise quadratic in u (see the .cpp): global minimum by an
//           exact sweep, then polished on the spectrally accurate JT near that minimum.
//   PEA JT  convex in (K, p): exact sweep in p nested in a golden-section search in K, then
//           polished likewise.
#pragma once

#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"

namespace springtune {

struct SpringOptimum {
  SpringSetting spring;
  double value = 0.0;  // the optimised index of this joint at the optimum
};

// polish_jt = false returns, for JT, the exact global minimum of the trapezoidal JT on the grid
// (TrapezoidalJT), before the polish on the accurate integral: what the robustness tests check.
SpringOptimum OptimalSpring(const JointSignals& s, ActuatorType type, const JointActuator& actuator,
                            CostIndex index, bool polish_jt = true);

// PEA only: the best preload for a fixed stiffness K (for the comparison and the J(K) sweep).
SpringOptimum BestPreload(const JointSignals& s, const JointActuator& actuator, CostIndex index,
                          double stiffness);

// Real roots of c3 x³ + c2 x² + c1 x + c0 (any leading coefficient, including zero), polished
// by Newton steps. Exposed for tests.
int RealCubicRoots(double c3, double c2, double c1, double c0, double roots[3]);

}  // namespace springtune
