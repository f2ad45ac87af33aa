// Private to proto: the "robot" block of a task that describes a spatial serial chain in URDF
// (contract.md "Robot from URDF"), read into the core's RobotModel. The XML is parsed by
// urdfdom (the parser ROS uses); what urdfdom lets pass or reports only to its console log is
// checked here, so that every problem becomes a Failure at "/robot/urdf" (naming the URDF
// element) or at "/robot/root", "/robot/tip", "/robot/gravity".
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "springtune/core/robot_model.hpp"

namespace springtune::proto::detail {

inline constexpr int kMaxUrdfJoints = 16;              // actuated joints on the path root → tip
inline constexpr std::size_t kMaxUrdfBytes = 1 << 20;  // of the inline URDF text

// The members a URDF robot block may have (besides "urdf_file", which only the CLI accepts and
// inlines before parsing; here it is refused with a message saying so).
bool IsUrdfRobot(const nlohmann::json& robot);

// Reads {"urdf", "root", "tip", "gravity"} at "/robot". Throws Failure (json_reader.hpp).
// The model's bodies carry the URDF joint names and their position limits (lower/upper; ±∞ for
// continuous joints and for lower = upper). What is ignored (a joint's friction) is added to
// *notes when given (the result's "warnings").
RobotModel ReadUrdfRobot(const nlohmann::json& robot, std::vector<std::string>* notes = nullptr);

}  // namespace springtune::proto::detail
