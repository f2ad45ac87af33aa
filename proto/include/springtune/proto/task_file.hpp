// A task file as the command line reads it: a URDF robot may name its URDF by
// "robot": {"urdf_file": "arm.urdf"} (relative to the task file's folder), which the CLI
// replaces by the file's text as "urdf" before it solves or submits; the daemon only ever sees
// inline URDF (contract.md "Robot from URDF").
#pragma once

#include <optional>
#include <string>

#include "springtune/proto/error.hpp"

namespace springtune::proto {

// Replaces /robot/urdf_file in the task text by /robot/urdf. `base_dir` is the folder relative
// paths start from ("" for the working directory). Text that is not a JSON object with such a
// member is left as it is (the task parser reports what is wrong with it). An error names
// /robot/urdf_file: a file that cannot be read, or a robot that also has "urdf".
std::optional<Error> InlineUrdfFile(std::string* task_text, const std::string& base_dir);

}  // namespace springtune::proto
