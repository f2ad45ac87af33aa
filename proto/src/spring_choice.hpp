// The dispatch of other springs than the optimal ones (issue 15, the paper's Table IV from one
// job): the springs a POST /v1/jobs/{id}/dispatch body names, and the motor reference and
// predictions re-planned for them on the job's link trajectory. Used by DispatchFromJob.
#pragma once

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/result_reader.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto::detail {

// Replaces the springs, θ_d, q_d, τ, predicted indices and spring_set of `dispatch` (built for
// the optimal springs, with the result's sample count) by those of `choice`, from the
// result as ReadResult read it. Throws
// proto::detail::Failure with a path under /springs (the choice) or /result (what it needs).
void ReplanForSprings(const Task& task, const ResultView& result,
                      const driver::SpringChoice& choice, driver::Dispatch* dispatch);

}  // namespace springtune::proto::detail
