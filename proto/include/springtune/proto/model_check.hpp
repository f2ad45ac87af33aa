// Safe dispatch (issue 15): is the robot a job was solved for the arm that is to run it? An arm
// announces its model in its hello (the task document's robot block, and optionally per joint
// the actuator's motor_inertia and motor); the daemon compares it with the job's before it
// sends a dispatch (409, code "model") and the driver SDK again on the arm (refusal "model").
//
// Every parameter is compared on its own, relatively: a and b agree when
//   |a − b| <= tolerance · max(|a|, |b|) + 1e-12
// (vectors — a URDF joint's origin, a COM — by their norms, matrices by their Frobenius norms),
// so a 0.1 m link is not a 0.3 m one at any tolerance below 67 %, while a length written to
// fewer digits passes. Planar arms compare plane, link count and each link's length, mass, com,
// inertia and damping; URDF chains, read as the task parser reads them, compare the joint count
// and per joint the origin, axis, mass, COM, inertia, damping and limits, and the gravity and
// tip frame; a planar arm is never a URDF chain. The differing fields are named in the task
// document's terms ("robot/links/1/length: the arm has 0.3, the job 0.1").
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace springtune::proto {

// The differences, one line each; empty when the job's robot is the arm's within `tolerance`.
// `arm_model` is a hello's model ({"robot", "actuator"?}); `job_robot` the job's robot block,
// `job_motor_inertia` and `job_motors` the dispatch's (per joint; motors' entries may be null).
// Never throws: a model that cannot be read is itself a difference.
std::vector<std::string> ModelDifferences(const nlohmann::json& arm_model,
                                          const nlohmann::json& job_robot,
                                          const std::vector<double>& job_motor_inertia,
                                          const nlohmann::json& job_motors, double tolerance);

// "the job's robot is not this arm's: F1; F2 (tolerance 2 % per parameter)", at most a few
// fields listed and the count of the others.
std::string DescribeModelDifferences(const std::vector<std::string>& differences, double tolerance);

}  // namespace springtune::proto
