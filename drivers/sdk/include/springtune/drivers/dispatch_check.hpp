// The generic checks a driver makes before it runs a dispatch (issue 5: "the driver checks it —
// joint count, limits, the installed springs against the optimal ones within a tolerance it
// reports — and accepts or refuses with a reason"). Free functions of the arm's description
// (its hello) and the dispatch, so that Arm::CheckDispatch composes them and an arm that
// overrides it can reuse the ones it keeps. Each answers a CheckOutcome whose code is the
// protocol's refusal code and whose reason names the joint, the sample, what was asked and
// what the arm allows.
//
// Springs: per joint the mismatch is |K_installed / K_wanted − 1| (relative, as the hello's
// spring_tolerance is); a rigid joint matches only a rigid one; a wanted K of 0 (a PEA joint
// without a parallel spring) matches only 0. PEA preloads are compared absolutely, within
// CheckTolerances::preload rad (the hello has no field for it).
//
// Joints and samples are counted from 1 in the reasons (they are for people).
//
// Limits: the link reference q_d within [position_min, position_max]; the feed-forward torque
// |τ| within `torque`; the motor speed |θ̇_d|, by the periodic forward difference at the
// reference's rate (what the arm will command streaming it), within `speed`.
#pragma once

#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers {

// The protocol's refusal codes (proto/DRIVERS.md).
inline constexpr const char* kRefusedJointCount = "joint_count";
inline constexpr const char* kRefusedSprings = "springs";
inline constexpr const char* kRefusedLimits = "limits";
inline constexpr const char* kRefusedModel = "model";
inline constexpr const char* kRefusedBusy = "busy";
inline constexpr const char* kRefusedInvalid = "invalid";

struct CheckOutcome {
  bool accepted = false;
  std::string code;    // when refused: one of the kRefused* codes
  std::string reason;  // when refused: for people, names the joint and the figures
  // When accepted: per joint |K_installed/K_wanted − 1|, 0 where the springs were set (or are
  // rigid as wanted). Empty is filled with zeros by the SDK.
  std::vector<double> stiffness_mismatch;

  static CheckOutcome Accept(std::vector<double> stiffness_mismatch = {});
  static CheckOutcome Refuse(std::string code, std::string reason);
};

struct CheckTolerances {
  double preload = 0.05;  // rad, |preload_installed − preload_wanted| of a PEA joint
  // Relative slack on the limits, so that a reference computed exactly at a bound passes.
  double limits_relative = 1e-9;
};

// The dispatch has as many joints as the arm (θ, q, τ and springs), and its actuator type.
CheckOutcome CheckJoints(const proto::driver::Hello& arm, const proto::driver::Dispatch& dispatch);

// The dispatch's robot (and motors) against the model the arm announces (hello.model), within
// hello.model_tolerance per parameter (proto/model_check.hpp); nothing to check without one.
// The daemon checks the same before it sends; this is the arm's own last line.
CheckOutcome CheckModel(const proto::driver::Hello& arm, const proto::driver::Dispatch& dispatch);

// The reference within the arm's limits (nothing to check when the hello has none).
CheckOutcome CheckLimits(const proto::driver::Hello& arm, const proto::driver::Dispatch& dispatch,
                         const CheckTolerances& tolerances = {});

// The installed springs (arm.springs) against the dispatch's within arm.spring_tolerance.
CheckOutcome CheckSprings(const proto::driver::Hello& arm, const proto::driver::Dispatch& dispatch,
                          const CheckTolerances& tolerances = {});

// |K_installed/K_wanted − 1| of one joint: 0 for rigid as wanted, +inf for a rigid/elastic
// disagreement or an installed K against a wanted 0.
double StiffnessMismatch(const proto::driver::InstalledSpring& installed,
                         const proto::driver::InstalledSpring& wanted);

}  // namespace springtune::drivers
