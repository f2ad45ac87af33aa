// The arm hooks' defaults (arm.hpp): the generic checks composed, and a fixed arm's springs.
#include "springtune/drivers/arm.hpp"

#include <utility>

namespace springtune::drivers {

ExecutionReport ExecutionReport::Completed(proto::driver::Report report) {
  ExecutionReport result;
  result.completed = true;
  result.report = std::move(report);
  return result;
}

ExecutionReport ExecutionReport::Failed(std::string reason) {
  ExecutionReport result;
  result.failure = std::move(reason);
  return result;
}

CheckOutcome Arm::CheckDispatch(const proto::driver::Dispatch& dispatch) {
  const proto::driver::Hello self = Describe();
  if (CheckOutcome joints = CheckJoints(self, dispatch); !joints.accepted) return joints;
  if (CheckOutcome model = CheckModel(self, dispatch); !model.accepted) return model;
  if (CheckOutcome limits = CheckLimits(self, dispatch); !limits.accepted) return limits;
  if (!self.adjustable_springs) return CheckSprings(self, dispatch);

  // Springs are set last, after every check that needs no hardware to move has passed.
  if (!SetSprings(dispatch.springs)) {
    return CheckOutcome::Refuse(kRefusedSprings,
                                "the arm could not set its springs to the dispatch's");
  }
  // Read back rather than trust the request: the mismatch reported is the one installed.
  CheckOutcome after = CheckSprings(Describe(), dispatch);
  if (!after.accepted) after.reason = "after setting the springs, " + after.reason;
  return after;
}

bool Arm::SetSprings(const std::vector<proto::driver::InstalledSpring>& /*springs*/) {
  return false;
}

}  // namespace springtune::drivers
