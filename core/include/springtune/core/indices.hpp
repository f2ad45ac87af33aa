// The cost indices of physics.md §3 (paper eq. 15–17) for one joint and one spring:
//   J1 = ∫ (τ ω)²,   J2 = ∫ τ²,   JT = γe/N² ∫ τ² + ∫ ℓ(τ ω, η).
// J1 and J2 have smooth periodic integrands: the periodic trapezoidal rule converges
// spectrally. ℓ has a kink where τω changes sign, which would cut the trapezoidal rule to
// second order; so ∫ℓ(x) = η∫x + (1 − η)∫max(x, 0) and the positive part is integrated between
// the zeros of the trigonometric interpolant of x (found by Newton from the sign changes on the
// grid) with its exact antiderivative: spectral again.
#pragma once

#include <Eigen/Core>

#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"

namespace springtune {

// ∫_0^T max(x(t), 0) dt for uniform samples of a smooth periodic x.
double PositivePartIntegral(const Eigen::VectorXd& x, double period);

// ∫ g(t) over {t : x(t) > 0}, for uniform samples of smooth periodic x and g: the derivative of
// ∫max(x, 0) along a direction in which x moves by g (the crossings' terms vanish as x = 0).
double PositiveSetIntegral(const Eigen::VectorXd& x, const Eigen::VectorXd& g, double period);

// J1, J2 and JT (NaN without motor data) of one joint with the given spring.
IndexSet JointIndices(const JointSignals& s, ActuatorType type, const JointActuator& actuator,
                      const SpringSetting& spring);

// JT by the plain trapezoidal rule: the objective the JT optimiser minimises exactly (see
// optimal_spring.hpp). It converges to JointIndices(...).JT at second order.
double TrapezoidalJT(const JointSignals& s, ActuatorType type, const MotorModel& motor,
                     const SpringSetting& spring);

}  // namespace springtune
