// A task and its result document -> the simulated arm and its reference (sim_arm_document.hpp).
// The result is read by proto's result reader, the one reading the dispatch and the job list
// share: a member it renames is renamed here too.
#include "springtune/drivers/sim_arm_document.hpp"

#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "springtune/proto/result_reader.hpp"

namespace springtune::drivers {
namespace {

using nlohmann::json;

Eigen::MatrixXd Matrix(const std::vector<std::vector<double>>& rows) {
  const auto n = static_cast<Eigen::Index>(rows.size());
  const auto samples = static_cast<Eigen::Index>(rows.empty() ? 0 : rows.front().size());
  Eigen::MatrixXd m(n, samples);
  for (Eigen::Index j = 0; j < n; ++j) {
    for (Eigen::Index k = 0; k < samples; ++k) {
      m(j, k) = rows[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
    }
  }
  return m;
}

// The result's springs for the arm: a SEA's null stiffness is rigid (K = +∞); a PEA has a
// finite stiffness and preload on every joint.
std::string SpringsOf(const proto::Task& task, const proto::ResultView& result,
                      std::vector<SpringSetting>* springs) {
  const int n = task.robot.dof();
  const bool pea = task.actuation.type == ActuatorType::kPea;
  if (result.actuator != task.actuation.type) {
    return std::string("/actuator: expected \"") + ToString(task.actuation.type) +
           "\" (the task's actuator type), got \"" + ToString(result.actuator) + "\"";
  }
  if (result.joints() != n) {
    return "/joint_names: expected " + std::to_string(n) + " joints (the task's), got " +
           std::to_string(result.joints());
  }
  if (pea && result.preload.empty()) {
    return "/preload: expected an array of " + std::to_string(n) + " preloads";
  }
  springs->assign(n, SpringSetting{});
  for (int j = 0; j < n; ++j) {
    const std::optional<double>& k = result.stiffness[j];
    if (pea && !k) return "/stiffness/" + std::to_string(j) + ": expected a finite number";
    (*springs)[j].stiffness = k ? *k : kInfinity;
    if (pea) {
      const std::optional<double>& p = result.preload[j];
      if (!p) return "/preload/" + std::to_string(j) + ": expected a finite number";
      (*springs)[j].preload = *p;
    }
  }
  return "";
}

}  // namespace

SimSetupOutcome SimSetupFromResult(const proto::Task& task, const json& result) {
  SimSetupOutcome out;
  try {
    const proto::ParsedResult read = proto::ReadResult(result);
    if (!read.ok()) {
      out.error = read.error->message;
      return out;
    }
    const proto::ResultView& r = *read.result;
    std::vector<SpringSetting> springs;
    if (std::string e = SpringsOf(task, r, &springs); !e.empty()) {
      out.error = e;
      return out;
    }
    if (r.trajectory.samples() < 3) {
      out.error = "/trajectory/q/0: expected at least 3 samples, got " +
                  std::to_string(r.trajectory.samples());
      return out;
    }
    SimSetup setup;
    setup.reference = ReferenceFromSamples(r.trajectory.period, Matrix(r.trajectory.q),
                                           Matrix(r.trajectory.theta), Matrix(r.trajectory.tau));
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
