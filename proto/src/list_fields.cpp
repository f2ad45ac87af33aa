// The job list's members of the task and result documents (list_fields.hpp).
#include "springtune/proto/list_fields.hpp"

#include <optional>
#include <stdexcept>

namespace springtune::proto {

using nlohmann::json;

TaskListFields ListFieldsOf(const Task& task) {
  TaskListFields f;
  f.name = task.name;
  f.index = springtune::ToString(task.index);
  f.actuator = springtune::ToString(task.actuation.type);
  f.trajectory = ToString(task.kind);
  return f;
}

ResultListFields ListFieldsOf(const ResultView& result) {
  ResultListFields f;
  f.savings_vs_rigid = result.savings_vs_rigid;
  json stiffness = json::array();
  for (const std::optional<double>& k : result.stiffness) {
    stiffness.push_back(k ? json(*k) : json(nullptr));
  }
  f.stiffness = stiffness.dump();
  return f;
}

ResultListFields ListFieldsOf(const json& result) {
  const ParsedResult read = ReadResult(result);
  if (!read.ok()) {
    throw std::invalid_argument("result list fields: " + read.error->message);
  }
  return ListFieldsOf(*read.result);
}

json ToJson(const ResultListFields& fields) {
  json out = {{"savings_vs_rigid", nullptr}, {"stiffness", nullptr}};
  if (fields.savings_vs_rigid) out["savings_vs_rigid"] = *fields.savings_vs_rigid;
  if (!fields.stiffness.empty()) out["stiffness"] = json::parse(fields.stiffness);
  return out;
}

ResultListFields ResultListFieldsFromJson(const json& object) {
  if (!object.is_object()) throw std::invalid_argument("result list fields: not an object");
  ResultListFields f;
  const auto savings = object.find("savings_vs_rigid");
  if (savings == object.end() || !(savings->is_number() || savings->is_null())) {
    throw std::invalid_argument("result list fields: savings_vs_rigid is not a number or null");
  }
  if (savings->is_number()) f.savings_vs_rigid = savings->get<double>();
  const auto stiffness = object.find("stiffness");
  if (stiffness == object.end()) {
    throw std::invalid_argument("result list fields: stiffness is missing");
  }
  if (!stiffness->is_null()) f.stiffness = stiffness->dump();
  return f;
}

}  // namespace springtune::proto
