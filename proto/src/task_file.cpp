// Inlining a task's URDF file (task_file.hpp).
#include "springtune/proto/task_file.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_text.hpp"

namespace springtune::proto {

std::optional<Error> InlineUrdfFile(std::string* task_text, const std::string& base_dir) {
  const std::string kPath = "/robot/urdf_file";
  nlohmann::json document;
  if (detail::ParseJsonText(*task_text, &document)) return std::nullopt;  // the parser says why
  if (!document.is_object()) return std::nullopt;
  const auto robot = document.find("robot");
  if (robot == document.end() || !robot->is_object()) return std::nullopt;
  const auto file = robot->find("urdf_file");
  if (file == robot->end()) return std::nullopt;
  if (!file->is_string()) {
    return Error{"type_error", kPath + ": expected the path of a URDF file (a string)", kPath};
  }
  if (robot->contains("urdf")) {
    return Error{"invalid_value",
                 kPath +
                     ": give the URDF either inline (\"urdf\") or as a file (\"urdf_file\"), "
                     "not both",
                 kPath};
  }
  std::string path = file->get<std::string>();
  if (!path.empty() && path[0] != '/' && !base_dir.empty()) path = base_dir + "/" + path;
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!in || in.bad()) {
    return Error{"io_error", kPath + ": cannot read " + path + ": " + std::strerror(errno), kPath};
  }
  robot->erase("urdf_file");
  (*robot)["urdf"] = text.str();
  *task_text = document.dump();
  return std::nullopt;
}

}  // namespace springtune::proto
