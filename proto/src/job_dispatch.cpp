// The dispatch of a succeeded job (driver_protocol.hpp DispatchFromJob): its task read by the
// task parser and its result by the result reader, turned into the reference, springs,
// waypoints and predictions an arm runs, and checked as the arm will check it.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "driver_message_errors.hpp"
#include "json_reader.hpp"
#include "spring_choice.hpp"
#include "springtune/core/kinematics.hpp"
#include "springtune/core/model.hpp"
#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/result_reader.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto::driver {
namespace {

using detail::Expect;
using detail::Fail;
using detail::Failure;
using nlohmann::json;

// The task's robot block as the task has it. Forwarded verbatim rather than rebuilt from the
// parsed RobotModel: a URDF robot is its URDF text (and its base and tip links), which the
// driver reads with the same parser, and the model check compares it member by member with the
// arm's own (model_check.hpp). The task parser has read and checked the block already; this is
// the dispatch's one look into the task document.
const json& RobotBlock(const json& task) { return task.at("robot"); }

// A motor of the parsed task, as the task's `motor` block.
json MotorJson(const MotorModel& m) {
  return {{"resistance", m.resistance},
          {"torque_constant", m.torque_constant},
          {"gear_ratio", m.gear_ratio},
          {"recovery", m.recovery}};
}

// The task's waypoints as points of the tip: a `point` as it is, a `q` through the forward
// kinematics of the task's robot.
std::vector<Waypoint> TaskWaypoints(const Task& task) {
  std::vector<Waypoint> waypoints;
  if (task.kind != Task::Kind::kOptimize) return waypoints;
  for (const springtune::Waypoint& tw : task.optimize_task.waypoints) {
    const Eigen::Vector3d p = tw.point ? *tw.point : TipPosition(task.robot, *tw.q);
    Waypoint w;
    w.time = tw.time;
    w.x = p.x();
    w.y = p.y();
    w.z = p.z();
    w.spatial = !task.robot.is_planar();
    waypoints.push_back(w);
  }
  return waypoints;
}

// An error of a document read inside another one, its path and message moved under `prefix`
// ("/task/robot/links: ..." for the task parser's "/robot/links: ...").
[[noreturn]] void FailWithin(const std::string& prefix, Error e) {
  const std::string message = !e.path.empty() && e.message.compare(0, e.path.size(), e.path) == 0
                                  ? e.message.substr(e.path.size())
                                  : ": " + e.message;
  e.path = prefix + e.path;
  e.message = e.path + message;
  throw Failure{std::move(e)};
}

Dispatch BuildDispatch(const json& task, const json& result, const std::string& execution,
                       const std::string& job, int cycles, const SpringChoice& choice) {
  Expect(cycles >= 1 && cycles <= kMaxCycles, "/cycles",
         "a number of cycles in [1, " + std::to_string(kMaxCycles) + "]", std::to_string(cycles));
  Dispatch d;
  d.execution = execution;
  d.job = job;
  d.cycles = cycles;

  // The task, read by the task parser (the one reading of the document): the robot, the
  // actuators, the waypoints.
  const ParsedTask parsed = ParseTaskJson(task);
  if (!parsed.ok()) {
    FailWithin("/task", *parsed.error);
  }
  const Task& t = *parsed.task;
  const int joints = t.robot.dof();
  const std::string links_path = t.robot.is_planar() ? "/task/robot/links" : "/task/robot/urdf";
  if (joints > kMaxJoints) {
    FailTooLarge(links_path, kMaxJoints, "joints (the most a driver may have)",
                 static_cast<std::size_t>(joints));
  }
  d.robot = RobotBlock(task);
  const bool pea = t.actuation.type == ActuatorType::kPea;
  d.actuator = pea ? "pea" : "sea";
  d.motors = json::array();
  for (const JointActuator& a : t.actuation.joints) {
    d.motor_inertia.push_back(a.motor_inertia);
    d.motors.push_back(a.motor ? MotorJson(*a.motor) : json(nullptr));
  }
  d.waypoints = TaskWaypoints(t);

  // The result, read by the result reader: the reference, the springs, the predictions.
  const ParsedResult read = ReadResult(result);
  if (!read.ok()) {
    FailWithin("/result", *read.error);
  }
  const ResultView& r = *read.result;
  if (r.actuator != t.actuation.type) {
    Fail("mismatch", "/result/actuator",
         "/result/actuator: expected \"" + d.actuator + "\" (as /task/actuator/type), got \"" +
             springtune::ToString(r.actuator) + "\"");
  }
  if (r.joints() != joints) {
    Fail("mismatch", "/result/joint_names",
         "/result/joint_names: expected " + Plural(joints, "joint", "joints") + " (as " +
             links_path + "), got " + std::to_string(r.joints()));
  }
  const std::string tp = "/result/trajectory";
  const std::size_t samples = r.trajectory.samples();
  if (samples < static_cast<std::size_t>(kMinReferenceSamples)) {
    Fail("invalid_value", tp + "/theta/0",
         tp + "/theta/0: expected at least " + std::to_string(kMinReferenceSamples) +
             " samples of one period to dispatch (the task's output.samples), got " +
             Plural(samples, "sample", "samples"));
  }
  d.period = r.trajectory.period;
  d.theta = r.trajectory.theta;
  d.q = r.trajectory.q;
  d.tau = r.trajectory.tau;
  d.rate_hz = static_cast<double>(samples) / d.period;
  if (pea && r.preload.empty()) {
    Fail("missing_field", "/result/preload",
         "/result/preload: expected one preload per joint of a PEA, got null");
  }
  for (int j = 0; j < joints; ++j) {
    InstalledSpring s;
    const std::optional<double>& k = r.stiffness[j];
    if (!k) {
      s.rigid = true;  // a SEA's optimum at K -> infinity
    } else {
      s.stiffness = *k;
      if (pea) s.preload = r.preload[j];
    }
    d.springs.push_back(s);
  }
  d.predicted = IndicesJson(r.indices);
  detail::ReplanForSprings(t, r, choice, &d);

  // The last line: the dispatch must pass the check the driver makes of it. The execution may
  // be left for the caller to fill in (it is created once the job is known to be dispatchable);
  // a placeholder of the longest id stands in for it meanwhile.
  Dispatch checked = d;
  if (checked.execution.empty()) checked.execution = std::string(kMaxIdLength, '0');
  const std::string text = Serialize(DaemonMessage{std::move(checked)});
  if (text.size() > kMaxFrameBytes) {
    Fail("too_large", tp,
         tp + ": the dispatch would take " + std::to_string(text.size()) +
             " bytes, more than a frame's " + std::to_string(kMaxFrameBytes) +
             " (fewer output.samples)");
  }
  const Parsed<DaemonMessage> check = ParseDaemonMessage(text);
  if (!check.ok()) {
    FailWithin("/dispatch", *check.error);
  }
  return d;
}

}  // namespace

Parsed<Dispatch> DispatchFromJob(const nlohmann::json& task, const nlohmann::json& result,
                                 const std::string& execution, const std::string& job, int cycles) {
  return DispatchFromJob(task, result, execution, job, cycles, SpringChoice{});
}

Parsed<Dispatch> DispatchFromJob(const nlohmann::json& task, const nlohmann::json& result,
                                 const std::string& execution, const std::string& job, int cycles,
                                 const SpringChoice& springs) {
  return Guard<Dispatch>(
      [&] { return BuildDispatch(task, result, execution, job, cycles, springs); });
}

}  // namespace springtune::proto::driver
