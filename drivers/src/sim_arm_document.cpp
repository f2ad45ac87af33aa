// A task and its result document -> the simulated arm and its reference (sim_arm_document.hpp).
#include "springtune/drivers/sim_arm_document.hpp"

#include <cmath>
#include <exception>
#include <string>
#include <vector>

namespace springtune::drivers {
namespace {

using nlohmann::json;

// Reads a number; `null` is +∞ when null_is_infinity (an unbounded or rigid SEA stiffness).
bool ReadNumber(const json& value, bool null_is_infinity, double* out) {
  if (value.is_null() && null_is_infinity) {
    *out = kInfinity;
    return true;
  }
  if (!value.is_number()) return false;
  *out = value.get<double>();
  return std::isfinite(*out);
}

// A joint-major n × N array of finite numbers, N the same in every row.
std::string ReadMatrix(const json& doc, const std::string& path, int n, Eigen::MatrixXd* out) {
  if (!doc.is_array() || static_cast<int>(doc.size()) != n) {
    return path + ": expected an array of " + std::to_string(n) + " rows (one per joint)";
  }
  const std::size_t N = doc[0].is_array() ? doc[0].size() : 0;
  if (N < 3) return path + "/0: expected an array of at least 3 numbers";
  out->resize(n, static_cast<Eigen::Index>(N));
  for (int j = 0; j < n; ++j) {
    const json& row = doc[j];
    if (!row.is_array() || row.size() != N) {
      return path + "/" + std::to_string(j) + ": expected " + std::to_string(N) + " numbers";
    }
    for (std::size_t k = 0; k < N; ++k) {
      if (!ReadNumber(row[k], false, &(*out)(j, static_cast<Eigen::Index>(k)))) {
        return path + "/" + std::to_string(j) + "/" + std::to_string(k) +
               ": expected a finite number";
      }
    }
  }
  return "";
}

std::string ReadSprings(const proto::Task& task, const json& result,
                        std::vector<SpringSetting>* springs) {
  const int n = task.robot.dof();
  const bool pea = task.actuation.type == ActuatorType::kPea;
  const json* stiffness =
      result.is_object() && result.contains("stiffness") ? &result["stiffness"] : nullptr;
  if (!stiffness || !stiffness->is_array() || static_cast<int>(stiffness->size()) != n) {
    return "/stiffness: expected an array of " + std::to_string(n) + " stiffnesses";
  }
  const json* preload = pea && result.contains("preload") ? &result["preload"] : nullptr;
  if (pea && (!preload || !preload->is_array() || static_cast<int>(preload->size()) != n)) {
    return "/preload: expected an array of " + std::to_string(n) + " preloads";
  }
  springs->assign(n, SpringSetting{});
  for (int j = 0; j < n; ++j) {
    if (!ReadNumber((*stiffness)[j], !pea, &(*springs)[j].stiffness)) {
      return "/stiffness/" + std::to_string(j) + ": expected a finite number" +
             (pea ? "" : " or null (rigid)");
    }
    if (pea && !ReadNumber((*preload)[j], false, &(*springs)[j].preload)) {
      return "/preload/" + std::to_string(j) + ": expected a finite number";
    }
  }
  return "";
}

std::string ReadReference(const proto::Task& task, const json& result, ArmReference* reference) {
  if (!result.contains("trajectory") || !result["trajectory"].is_object()) {
    return "/trajectory: expected the result's trajectory block";
  }
  const json& block = result["trajectory"];
  double period = 0.0;
  if (!block.contains("period") || !ReadNumber(block["period"], false, &period) || period <= 0.0) {
    return "/trajectory/period: expected a positive number";
  }
  const int n = task.robot.dof();
  Eigen::MatrixXd q, theta, tau;
  const char* names[] = {"q", "theta", "tau"};
  Eigen::MatrixXd* targets[] = {&q, &theta, &tau};
  for (int i = 0; i < 3; ++i) {
    const std::string path = std::string("/trajectory/") + names[i];
    if (!block.contains(names[i])) return path + ": missing";
    if (std::string e = ReadMatrix(block[names[i]], path, n, targets[i]); !e.empty()) return e;
  }
  if (theta.cols() != q.cols() || tau.cols() != q.cols()) {
    return "/trajectory: q, theta and tau must have the same number of samples";
  }
  *reference = ReferenceFromSamples(period, q, theta, tau);
  return "";
}

}  // namespace

SimSetupOutcome SimSetupFromResult(const proto::Task& task, const json& result) {
  SimSetupOutcome out;
  try {
    if (!result.is_object()) {
      out.error = "expected a result document (a JSON object)";
      return out;
    }
    std::vector<SpringSetting> springs;
    if (std::string e = ReadSprings(task, result, &springs); !e.empty()) {
      out.error = e;
      return out;
    }
    SimSetup setup;
    if (std::string e = ReadReference(task, result, &setup.reference); !e.empty()) {
      out.error = e;
      return out;
    }
    if (task.kind == proto::Task::Kind::kOptimize) {
      for (const Waypoint& w : task.optimize_task.waypoints) {
        if (w.point) {
          setup.reference.waypoints.push_back({w.time, *w.point});
        } else if (w.q) {
          setup.reference.waypoints.push_back(WaypointFromJoints(task.robot, w.time, *w.q));
        }
      }
    }
    setup.model = MakeSimArmModel(task.robot, task.actuation, springs);
    setup.model.Validate();
    setup.reference.Validate();
    out.setup = std::move(setup);
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

}  // namespace springtune::drivers
