// The simulated arm of a solved task: the arm and actuation of the task with the result
// document's springs installed, and the result's `trajectory` block (θ_d, q_d, τ_ff over one
// period; proto/README.md "Result document") as its reference, with the task's waypoints (an
// `optimize` task's; joint-space ones through ForwardKinematics) to measure against. This is
// the one place the drivers read the wire format; the simulation itself takes core types.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm_model.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::drivers {

struct SimSetup {
  SimArmModel model;
  ArmReference reference;
};

// Exactly one of the two is set; error names the result document's field by JSON pointer.
struct SimSetupOutcome {
  std::optional<SimSetup> setup;
  std::string error;

  bool ok() const { return setup.has_value(); }
};

// Never throws.
SimSetupOutcome SimSetupFromResult(const proto::Task& task, const nlohmann::json& result);

}  // namespace springtune::drivers
