// The arm-driver protocol's writers (driver_protocol.hpp): each message as the JSON text its
// reader (driver_message_readers.cpp) takes back, optional fields that are empty left out.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::proto::driver {
namespace {

using nlohmann::json;

json SpringJson(const InstalledSpring& s) {
  json out = json::object();
  if (s.rigid) out["rigid"] = true;
  if (!s.rigid || s.stiffness != 0.0) out["stiffness"] = s.stiffness;
  if (s.preload) out["preload"] = *s.preload;
  return out;
}

json SpringsJson(const std::vector<InstalledSpring>& springs) {
  json out = json::array();
  for (const InstalledSpring& s : springs) out.push_back(SpringJson(s));
  return out;
}

json LimitsJson(const JointLimits& l) {
  json out = json::object();
  if (l.torque) out["torque"] = *l.torque;
  if (l.speed) out["speed"] = *l.speed;
  if (l.position_min) out["position_min"] = *l.position_min;
  if (l.position_max) out["position_max"] = *l.position_max;
  return out;
}

json ToJson(const Hello& m) {
  json out = {{"type", "hello"},
              {"protocol", m.protocol},
              {"name", m.name},
              {"joints", m.joints},
              {"actuator", m.actuator},
              {"springs", SpringsJson(m.springs)},
              {"spring_tolerance", m.spring_tolerance}};
  if (!m.limits.empty()) {
    json limits = json::array();
    for (const JointLimits& l : m.limits) limits.push_back(LimitsJson(l));
    out["limits"] = std::move(limits);
  }
  if (m.adjustable_springs) out["adjustable_springs"] = true;
  if (!m.software.empty()) out["software"] = m.software;
  if (!m.model.is_null()) {
    out["model"] = m.model;
    out["model_tolerance"] = m.model_tolerance;
  }
  return out;
}

json ToJson(const Heartbeat& m) {
  json out = {{"type", "heartbeat"}, {"state", m.state}};
  if (!m.execution.empty()) out["execution"] = m.execution;
  return out;
}

json ToJson(const Accepted& m) {
  return {{"type", "accepted"},
          {"execution", m.execution},
          {"stiffness_mismatch", m.stiffness_mismatch}};
}

json ToJson(const Refused& m) {
  return {{"type", "refused"}, {"execution", m.execution}, {"code", m.code}, {"reason", m.reason}};
}

json ToJson(const Telemetry& m) {
  json out = {{"type", "telemetry"}, {"execution", m.execution}, {"t", m.t}, {"q", m.q},
              {"theta", m.theta},    {"current", m.current}};
  if (!m.q_d.empty()) out["q_d"] = m.q_d;
  if (!m.theta_d.empty()) out["theta_d"] = m.theta_d;
  if (!m.tau_d.empty()) out["tau_d"] = m.tau_d;
  if (!m.tau.empty()) out["tau"] = m.tau;
  return out;
}

json ToJson(const Report& m) {
  json out = {{"type", "report"},   {"execution", m.execution},
              {"cycles", m.cycles}, {"measured", m.measured},
              {"i_rms", m.i_rms},   {"tracking_error", m.tracking_error}};
  if (!m.waypoint_distance.empty()) out["waypoint_distance"] = m.waypoint_distance;
  return out;
}

json ToJson(const Failed& m) {
  return {{"type", "failed"}, {"execution", m.execution}, {"reason", m.reason}};
}

json ToJson(const Welcome& m) {
  return {{"type", "welcome"}, {"protocol", m.protocol}, {"heartbeat_s", m.heartbeat_s}};
}

json ToJson(const Rejected& m) {
  return {{"type", "rejected"}, {"code", m.code}, {"reason", m.reason}};
}

json ToJson(const Dispatch& m) {
  json out = {{"type", "dispatch"},
              {"execution", m.execution},
              {"job", m.job},
              {"cycles", m.cycles},
              {"period", m.period},
              {"rate_hz", m.rate_hz},
              {"actuator", m.actuator},
              {"theta", m.theta},
              {"q", m.q},
              {"tau", m.tau},
              {"springs", SpringsJson(m.springs)},
              {"predicted", m.predicted},
              {"robot", m.robot},
              {"motors", m.motors},
              {"motor_inertia", m.motor_inertia},
              {"spring_set", m.spring_set}};
  if (!m.waypoints.empty()) {
    json waypoints = json::array();
    for (const Waypoint& w : m.waypoints) {
      json point = w.spatial ? json{w.x, w.y, w.z} : json{w.x, w.y};
      waypoints.push_back({{"time", w.time}, {"point", std::move(point)}});
    }
    out["waypoints"] = std::move(waypoints);
  }
  return out;
}

json ToJson(const Abort& m) {
  return {{"type", "abort"}, {"execution", m.execution}, {"reason", m.reason}};
}

// Ill-formed UTF-8 in a hand-built string is replaced rather than thrown about.
std::string Dump(const json& document) {
  return document.dump(-1, ' ', false, json::error_handler_t::replace);
}

const char* Name(const Hello& /*m*/) { return "hello"; }
const char* Name(const Heartbeat& /*m*/) { return "heartbeat"; }
const char* Name(const Accepted& /*m*/) { return "accepted"; }
const char* Name(const Refused& /*m*/) { return "refused"; }
const char* Name(const Telemetry& /*m*/) { return "telemetry"; }
const char* Name(const Report& /*m*/) { return "report"; }
const char* Name(const Failed& /*m*/) { return "failed"; }
const char* Name(const Welcome& /*m*/) { return "welcome"; }
const char* Name(const Rejected& /*m*/) { return "rejected"; }
const char* Name(const Dispatch& /*m*/) { return "dispatch"; }
const char* Name(const Abort& /*m*/) { return "abort"; }

}  // namespace

std::string Serialize(const DriverMessage& message) {
  return Dump(std::visit([](const auto& m) { return ToJson(m); }, message));
}

std::string Serialize(const DaemonMessage& message) {
  return Dump(std::visit([](const auto& m) { return ToJson(m); }, message));
}

const char* TypeOf(const DriverMessage& message) {
  return std::visit([](const auto& m) { return Name(m); }, message);
}

const char* TypeOf(const DaemonMessage& message) {
  return std::visit([](const auto& m) { return Name(m); }, message);
}

}  // namespace springtune::proto::driver
