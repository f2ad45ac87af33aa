// Private to proto: what the parser refuses as physically absurd (issue 18). Valid JSON with a
// Fourier amplitude of 1e10 rad, a sample of 2^64 rad or a damping of 1e100 is no lab's task,
// and it held a worker for minutes (the integration grid and the root finders chase harmonics
// that such values create). The bounds lie far beyond any arm a lab builds, so no real task
// meets them, and each refusal names the field and its bound (proto/README.md, "Physical
// bounds"). A plausible-but-odd value (an angle beyond 2π, a 6 m link) is a warning instead.
#pragma once

#include <cmath>
#include <string>

#include "json_reader.hpp"

namespace springtune::proto::detail {

inline constexpr double kMaxAngle = 1e3;           // rad: trajectory values, amplitudes, preload
inline constexpr double kMaxLength = 100.0;        // m: a link's length and com, a point
inline constexpr double kMaxMass = 1e5;            // kg
inline constexpr double kMaxInertia = 1e5;         // kg·m²: a link's and a motor's
inline constexpr double kMaxDamping = 1e5;         // N·m·s/rad
inline constexpr double kMaxStiffness = 1e12;      // N·m/rad
inline constexpr double kMinPeriod = 1e-3;         // s
inline constexpr double kMaxPeriod = 1e5;          // s
inline constexpr double kMaxGearRatio = 1e5;       //
inline constexpr double kMaxResistance = 1e6;      // Ω
inline constexpr double kMaxTorqueConstant = 1e3;  // N·m/A
// Ω, the least resistance: a winding without it leaves JT without its copper term γe/N² ∫τ², the
// only term strictly convex in the spring, and the JT-optimal spring undetermined (with every
// η = 1, ∫τω and so JT do not depend on K at all). Issue 18's solve fuzzer: with a resistance
// of 0 the optimum jumped between grids and the integration doubled to its largest grid.
inline constexpr double kMinResistance = 1e-6;

// Fails with "invalid_value": "<path>: expected <what> of at most <bound> <unit> in magnitude
// (the physical bounds of proto/README.md), got <value>".
inline void ExpectWithin(double value, double bound, const std::string& path,
                         const std::string& what, const std::string& unit) {
  if (std::fabs(value) <= bound) return;
  Fail("invalid_value", path,
       path + ": expected " + what + " of at most " + FormatNumber(bound) +
           (unit.empty() ? "" : " " + unit) +
           " in magnitude (the physical bounds of proto/README.md), got " + FormatNumber(value));
}

}  // namespace springtune::proto::detail
