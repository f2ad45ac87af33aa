// Private to proto: the member names of the result document (proto/README.md "Result
// document") that ResultDocument writes and ReadResult reads. One spelling for both, so that a
// renamed member is renamed for the reader too, and result_reader_test's round trip of the
// writer's documents fails if the two ever drift apart.
#pragma once

namespace springtune::proto::detail::result_field {

inline constexpr const char* kActuator = "actuator";
inline constexpr const char* kJointNames = "joint_names";
inline constexpr const char* kStiffness = "stiffness";
inline constexpr const char* kPreload = "preload";
inline constexpr const char* kIndices = "indices";
inline constexpr const char* kSavingsVsRigid = "savings_vs_rigid";
inline constexpr const char* kTrajectory = "trajectory";
inline constexpr const char* kComparison = "comparison";
inline constexpr const char* kIntegration = "integration";
inline constexpr const char* kFourier = "fourier";  // an optimize task's result only

// Of a `comparison` entry (with kStiffness, kPreload).
inline constexpr const char* kLabel = "label";

// Of `integration`.
inline constexpr const char* kSamples = "samples";

// Of `fourier` (with kPeriod): {period, joints: [{offset, cos, sin}]}.
inline constexpr const char* kJoints = "joints";
inline constexpr const char* kOffset = "offset";
inline constexpr const char* kCos = "cos";
inline constexpr const char* kSin = "sin";

// Of `trajectory`.
inline constexpr const char* kPeriod = "period";
inline constexpr const char* kTheta = "theta";
inline constexpr const char* kQ = "q";
inline constexpr const char* kTau = "tau";

// Of `indices`.
inline constexpr const char* kJ1 = "J1";
inline constexpr const char* kJ2 = "J2";
inline constexpr const char* kJT = "JT";

}  // namespace springtune::proto::detail::result_field
