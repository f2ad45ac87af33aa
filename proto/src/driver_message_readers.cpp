// The arm-driver protocol's readers (driver_protocol.hpp): one reader per message, each checking
// its members in the order of proto/DRIVERS.md and failing at the first problem with the
// member's JSON pointer. The readers are what stands between a socket and the daemon (or an
// arm), so nothing escapes them: the entry points catch everything. The writers that invert
// them are driver_message_writers.cpp; the dispatch of a job, job_dispatch.cpp.
#include "springtune/proto/driver_protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "driver_message_errors.hpp"
#include "json_reader.hpp"
#include "json_text.hpp"
#include "springtune/core/model.hpp"
#include "urdf_robot.hpp"

namespace springtune::proto::driver {
namespace {

using detail::Child;
using detail::CodePoints;
using detail::Describe;
using detail::Expect;
using detail::Fail;
using detail::Failure;
using detail::FormatNumber;
using detail::ObjectReader;
using detail::ReadArray;
using detail::ReadBoolean;
using detail::ReadChoice;
using detail::ReadNumber;
using detail::ReadString;
using nlohmann::json;

// ---- values --------------------------------------------------------------------------------

bool IsIdCharacter(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

// A driver's name or an execution or job id: [A-Za-z0-9_.-]{1,64}. Ids go into URLs, logs and
// file names, so nothing that needs escaping anywhere.
std::string ReadId(const json& value, const std::string& path, const char* what) {
  std::string id = ReadString(value, path);
  const std::size_t length = CodePoints(id);
  if (length > static_cast<std::size_t>(kMaxIdLength)) {
    Fail("too_large", path,
         path + ": expected " + what + " of at most " + std::to_string(kMaxIdLength) +
             " characters, got " + std::to_string(length));
  }
  Expect(!id.empty() && std::all_of(id.begin(), id.end(), IsIdCharacter), path,
         std::string(what) + " of 1 to " + std::to_string(kMaxIdLength) +
             " characters from A-Z a-z 0-9 _ . -",
         Describe(value));
  return id;
}

// Free text (a reason, the software's name): any string of at most kMaxTextLength code points.
std::string ReadText(const json& value, const std::string& path) {
  std::string text = ReadString(value, path);
  const std::size_t length = CodePoints(text);
  if (length > static_cast<std::size_t>(kMaxTextLength)) {
    FailTooLarge(path, kMaxTextLength, "characters", length);
  }
  return text;
}

int RequireIntegerIn(const ObjectReader& r, const char* key, std::int64_t lo, std::int64_t hi,
                     const std::string& expected) {
  const std::int64_t v = detail::ReadInteger(r.Require(key), r.PathOf(key));
  Expect(v >= lo && v <= hi, r.PathOf(key), expected, std::to_string(v));
  return static_cast<int>(v);
}

double RequirePositive(const ObjectReader& r, const char* key, const char* unit,
                       const std::string& expected) {
  const double x = r.RequireNumber(key, unit);
  Expect(x > 0.0, r.PathOf(key), expected, FormatNumber(x));
  return x;
}

// An array of finite numbers, each >= 0 when `non_negative`.
std::vector<double> ReadNumbers(const json& value, const std::string& path, std::string_view unit,
                                bool non_negative) {
  ReadArray(value, path);
  std::vector<double> out;
  out.reserve(value.size());
  for (std::size_t k = 0; k < value.size(); ++k) {
    const json& v = value[k];
    // Inline fast path: sample arrays hold up to a hundred thousand values.
    const bool plain = v.is_number_float() || v.is_number_integer();
    const double x = plain && std::isfinite(v.get<double>()) ? v.get<double>()
                                                             : ReadNumber(v, Child(path, k), unit);
    if (non_negative && x < 0.0) {
      Fail("invalid_value", Child(path, k),
           Child(path, k) + ": expected a number >= 0" +
               (unit.empty() ? std::string() : " " + std::string(unit)) + ", got " +
               FormatNumber(x));
    }
    out.push_back(x);
  }
  return out;
}

// The joint count a per-joint array sets: 1..kMaxJoints.
int JointCount(const json& array, const std::string& path) {
  Expect(!array.empty(), path, "at least 1 joint", "an empty array");
  if (array.size() > static_cast<std::size_t>(kMaxJoints)) {
    FailTooLarge(path, kMaxJoints, "joints", array.size());
  }
  return static_cast<int>(array.size());
}

// A per-joint array must have one entry per joint of `from` (the field that set the count).
void CheckJoints(const json& array, const std::string& path, int joints, const std::string& from) {
  if (array.size() != static_cast<std::size_t>(joints)) {
    Fail("mismatch", path,
         path + ": expected " + Plural(joints, "entry", "entries") + " (one per joint of " + from +
             "), got " + std::to_string(array.size()));
  }
}

// Per-joint numbers: the count is set by this array when `*joints` is 0, else checked.
std::vector<double> ReadPerJoint(const json& value, const std::string& path, std::string_view unit,
                                 int* joints, std::string* from) {
  ReadArray(value, path);
  if (*joints == 0) {
    *joints = JointCount(value, path);
    *from = path;
  } else {
    CheckJoints(value, path, *joints, *from);
  }
  return ReadNumbers(value, path, unit, true);
}

// The shape of joint-major sample arrays [joint][sample] that must agree: set by the first
// array read (or given), checked on the others.
struct Shape {
  int joints = 0;  // 0: set by the next array
  std::string joints_from;
  std::size_t samples = 0;  // 0: set by the next array's first row, within the bounds below
  std::string samples_from;
  std::size_t min_samples = 1;
  std::size_t max_samples = 1;
  std::string min_hint;  // why min_samples, for the message
};

std::vector<std::vector<double>> ReadSampleRows(const json& value, const std::string& path,
                                                std::string_view unit, Shape* shape) {
  ReadArray(value, path);
  if (shape->joints == 0) {
    shape->joints = JointCount(value, path);
    shape->joints_from = path;
  } else if (value.size() != static_cast<std::size_t>(shape->joints)) {
    Fail("mismatch", path,
         path + ": expected " + Plural(shape->joints, "sample array", "sample arrays") +
             " (one per joint, as " + shape->joints_from + "), got " +
             std::to_string(value.size()));
  }
  // Sizes first: a wrong count is reported before a million numbers are read.
  for (std::size_t j = 0; j < value.size(); ++j) {
    const std::string p = Child(path, j);
    const json& row = ReadArray(value[j], p);
    if (shape->samples == 0) {
      Expect(row.size() >= shape->min_samples, p,
             "at least " + Plural(shape->min_samples, "sample", "samples") + shape->min_hint,
             row.empty() ? "an empty array" : Plural(row.size(), "sample", "samples"));
      if (row.size() > shape->max_samples) {
        FailTooLarge(p, shape->max_samples, "samples", row.size());
      }
      shape->samples = row.size();
      shape->samples_from = p;
    } else if (row.size() != shape->samples) {
      Fail("mismatch", p,
           p + ": expected " + Plural(shape->samples, "sample", "samples") + " (as many as " +
               shape->samples_from + "), got " + std::to_string(row.size()));
    }
  }
  std::vector<std::vector<double>> rows;
  rows.reserve(value.size());
  for (std::size_t j = 0; j < value.size(); ++j) {
    rows.push_back(ReadNumbers(value[j], Child(path, j), unit, false));
  }
  return rows;
}

// {"J1", "J2", "JT"}, each a number or null (not computed).
json ReadIndices(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"J1", "J2", "JT"});
  json out = json::object();
  const std::array<std::pair<const char*, const char*>, 3> units{
      {{"J1", "W²·s"}, {"J2", "N²·m²·s"}, {"JT", "J"}}};
  for (const auto& [key, unit] : units) {
    const json& v = r.Require(key);
    out[key] = v.is_null() ? json(nullptr) : json(ReadNumber(v, r.PathOf(key), unit));
  }
  return out;
}

// ---- springs, limits, model ----------------------------------------------------------------

// {"rigid", "stiffness", "preload"}: a rigid joint has neither spring nor preload; a SEA spring
// is > 0 N·m/rad; a PEA spring >= 0 with an optional preload.
InstalledSpring ReadSpring(const json& value, const std::string& path, bool pea) {
  const ObjectReader r(value, path, {"rigid", "stiffness", "preload"});
  InstalledSpring s;
  if (const json* rigid = r.Find("rigid")) s.rigid = ReadBoolean(*rigid, r.PathOf("rigid"));
  const json* preload = r.Find("preload");
  const bool has_preload = preload != nullptr && !preload->is_null();
  if (s.rigid) {
    if (const json* k = r.Find("stiffness")) {
      const double x = ReadNumber(*k, r.PathOf("stiffness"), "N·m/rad");
      Expect(x == 0.0, r.PathOf("stiffness"), "0 or no stiffness on a rigid joint (rigid: true)",
             FormatNumber(x));
    }
    if (has_preload) {
      Fail("invalid_value", r.PathOf("preload"),
           r.PathOf("preload") + ": a rigid joint (rigid: true) has no spring, so no preload");
    }
    return s;
  }
  s.stiffness = r.RequireNumber("stiffness", "N·m/rad");
  if (pea) {
    Expect(s.stiffness >= 0.0, r.PathOf("stiffness"), "a stiffness >= 0 N·m/rad",
           FormatNumber(s.stiffness));
  } else {
    Expect(s.stiffness > 0.0, r.PathOf("stiffness"),
           "a stiffness > 0 N·m/rad for a SEA (a joint without spring is rigid: true)",
           FormatNumber(s.stiffness));
  }
  if (has_preload) {
    if (!pea) {
      Fail("invalid_value", r.PathOf("preload"),
           r.PathOf("preload") +
               ": preload applies to \"pea\" actuators only (the spring of a SEA sits between "
               "motor and link and has no preload)");
    }
    s.preload = ReadNumber(*preload, r.PathOf("preload"), "rad");
  }
  return s;
}

std::vector<InstalledSpring> ReadSprings(const json& value, const std::string& path, int joints,
                                         const std::string& from, bool pea) {
  ReadArray(value, path);
  CheckJoints(value, path, joints, from);
  std::vector<InstalledSpring> springs;
  springs.reserve(value.size());
  for (std::size_t j = 0; j < value.size(); ++j) {
    springs.push_back(ReadSpring(value[j], Child(path, j), pea));
  }
  return springs;
}

JointLimits ReadJointLimits(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"torque", "speed", "position_min", "position_max"});
  JointLimits l;
  l.torque = r.OptionalNumber("torque", "N·m");
  if (l.torque) {
    Expect(*l.torque > 0.0, r.PathOf("torque"), "a torque bound > 0 N·m (leave it out for none)",
           FormatNumber(*l.torque));
  }
  l.speed = r.OptionalNumber("speed", "rad/s");
  if (l.speed) {
    Expect(*l.speed > 0.0, r.PathOf("speed"), "a speed bound > 0 rad/s (leave it out for none)",
           FormatNumber(*l.speed));
  }
  l.position_min = r.OptionalNumber("position_min", "rad");
  l.position_max = r.OptionalNumber("position_max", "rad");
  if (l.position_min && l.position_max) {
    Expect(*l.position_max > *l.position_min, r.PathOf("position_max"),
           "position_max > position_min (" + FormatNumber(*l.position_min) + " rad)",
           FormatNumber(*l.position_max));
  }
  return l;
}

// The task's robot block (proto/README.md), with as many joints as the reference has: a planar
// arm's links, or a URDF chain read by the task parser's own reader.
void CheckRobot(const json& value, const std::string& path, int joints, const std::string& from) {
  if (detail::IsUrdfRobot(value)) {
    const RobotModel robot = detail::ReadUrdfRobot(value);
    if (robot.dof() != joints) {
      Fail("mismatch", Child(path, "urdf"),
           Child(path, "urdf") + ": the URDF chain has " + Plural(robot.dof(), "joint", "joints") +
               ", " + from + " " + std::to_string(joints));
    }
    return;
  }
  const ObjectReader robot(value, path, {"plane", "links"});
  ReadChoice(robot.Require("plane"), robot.PathOf("plane"), {"horizontal", "vertical"});
  const std::string links_path = robot.PathOf("links");
  const json& links = ReadArray(robot.Require("links"), links_path);
  CheckJoints(links, links_path, joints, from);
  for (std::size_t j = 0; j < links.size(); ++j) {
    const ObjectReader r(links[j], Child(links_path, j),
                         {"length", "mass", "com", "inertia", "damping"});
    const double length = r.RequireNumber("length", "m");
    Expect(length > 0.0, r.PathOf("length"), "a length > 0 m", FormatNumber(length));
    const double mass = r.RequireNumber("mass", "kg");
    Expect(mass >= 0.0, r.PathOf("mass"), "a mass >= 0 kg", FormatNumber(mass));
    r.RequireNumber("com", "m");
    const double inertia = r.RequireNumber("inertia", "kg·m²");
    Expect(inertia >= 0.0, r.PathOf("inertia"), "an inertia >= 0 kg·m²", FormatNumber(inertia));
    const double damping = r.RequireNumber("damping", "N·m·s/rad");
    Expect(damping >= 0.0, r.PathOf("damping"), "a damping >= 0 N·m·s/rad", FormatNumber(damping));
  }
}

// Per joint the task's motor block or null.
void CheckMotors(const json& value, const std::string& path, int joints, const std::string& from) {
  ReadArray(value, path);
  CheckJoints(value, path, joints, from);
  for (std::size_t j = 0; j < value.size(); ++j) {
    if (value[j].is_null()) continue;
    const ObjectReader r(value[j], Child(path, j),
                         {"resistance", "torque_constant", "gear_ratio", "recovery"});
    const double resistance = r.RequireNumber("resistance", "Ω");
    Expect(resistance >= 0.0, r.PathOf("resistance"), "a resistance >= 0 Ω",
           FormatNumber(resistance));
    RequirePositive(r, "torque_constant", "N·m/A", "a torque constant > 0 N·m/A");
    RequirePositive(r, "gear_ratio", "", "a gear ratio > 0");
    const double recovery = r.RequireNumber("recovery", "");
    Expect(recovery >= 0.0 && recovery <= 1.0, r.PathOf("recovery"),
           "a recovered share of braking power in [0, 1]", FormatNumber(recovery));
  }
}

std::vector<Waypoint> ReadWaypoints(const json& value, const std::string& path, double period) {
  ReadArray(value, path);
  if (value.size() > static_cast<std::size_t>(kMaxWaypoints)) {
    FailTooLarge(path, kMaxWaypoints, "waypoints", value.size());
  }
  std::vector<Waypoint> waypoints;
  for (std::size_t i = 0; i < value.size(); ++i) {
    const ObjectReader r(value[i], Child(path, i), {"time", "point"});
    Waypoint w;
    w.time = r.RequireNumber("time", "s");
    Expect(w.time >= 0.0 && w.time < period, r.PathOf("time"),
           "a time in [0, period) = [0, " + FormatNumber(period) + ") s", FormatNumber(w.time));
    const std::string pp = r.PathOf("point");
    const json& point = ReadArray(r.Require("point"), pp);
    Expect(point.size() == 2 || point.size() == 3, pp,
           "a tip point [x, y] (planar) or [x, y, z] of numbers (m)", Describe(point));
    w.x = ReadNumber(point[0], Child(pp, 0), "m");
    w.y = ReadNumber(point[1], Child(pp, 1), "m");
    w.spatial = point.size() == 3;
    if (w.spatial) w.z = ReadNumber(point[2], Child(pp, 2), "m");
    waypoints.push_back(w);
  }
  return waypoints;
}

// ---- driver -> daemon ----------------------------------------------------------------------

// The version is read before the unknown-field check: a driver of another version may well
// send fields this one does not know, and must hear that its version is the problem.
int ReadProtocol(const json& document) {
  const auto it = document.find("protocol");
  if (it == document.end()) {
    Fail("missing_field", "/protocol",
         "/protocol: required field \"protocol\" is missing (this daemon speaks version " +
             std::to_string(kProtocolVersion) + ")");
  }
  const std::int64_t version = detail::ReadInteger(*it, "/protocol");
  if (version != kProtocolVersion) {
    Fail("protocol_version", "/protocol",
         "/protocol: expected protocol version " + std::to_string(kProtocolVersion) + ", got " +
             std::to_string(version));
  }
  return kProtocolVersion;
}

Hello ReadHello(const json& document) {
  Hello h;
  h.protocol = ReadProtocol(document);
  const ObjectReader r(
      document, "",
      {"type", "protocol", "name", "joints", "actuator", "springs", "limits", "adjustable_springs",
       "spring_tolerance", "software", "model", "model_tolerance"});
  h.name = ReadId(r.Require("name"), "/name", "a name");
  const std::int64_t joints = detail::ReadInteger(r.Require("joints"), "/joints");
  Expect(joints >= 1, "/joints", "at least 1 joint", std::to_string(joints));
  if (joints > kMaxJoints) {
    FailTooLarge("/joints", kMaxJoints, "joints", static_cast<std::size_t>(joints));
  }
  h.joints = static_cast<int>(joints);
  const bool pea = ReadChoice(r.Require("actuator"), "/actuator", {"sea", "pea"}) == 1;
  h.actuator = pea ? "pea" : "sea";
  h.springs = ReadSprings(r.Require("springs"), "/springs", h.joints, "/joints", pea);
  if (const json* limits = r.Find("limits")) {
    ReadArray(*limits, "/limits");
    if (!limits->empty() && limits->size() != static_cast<std::size_t>(h.joints)) {
      Fail("mismatch", "/limits",
           "/limits: expected " + Plural(h.joints, "entry", "entries") +
               " (one per joint of /joints) or none, got " + std::to_string(limits->size()));
    }
    for (std::size_t j = 0; j < limits->size(); ++j) {
      h.limits.push_back(ReadJointLimits((*limits)[j], Child("/limits", j)));
    }
  }
  if (const json* adjustable = r.Find("adjustable_springs")) {
    h.adjustable_springs = ReadBoolean(*adjustable, "/adjustable_springs");
  }
  if (const auto tolerance = r.OptionalNumber("spring_tolerance", "")) {
    Expect(*tolerance > 0.0 && *tolerance <= 1.0, "/spring_tolerance",
           "a relative stiffness tolerance in (0, 1]", FormatNumber(*tolerance));
    h.spring_tolerance = *tolerance;
  }
  if (const json* software = r.Find("software")) h.software = ReadText(*software, "/software");
  if (const json* model = r.Find("model"); model != nullptr && !model->is_null()) {
    const ObjectReader m(*model, "/model", {"robot", "actuator"});
    CheckRobot(m.Require("robot"), "/model/robot", h.joints, "/joints");
    if (const json* actuator = m.Find("actuator")) {
      const ObjectReader a(*actuator, "/model/actuator", {"type", "joints"});
      if (const json* joints = a.Find("joints")) {
        ReadArray(*joints, "/model/actuator/joints");
        CheckJoints(*joints, "/model/actuator/joints", h.joints, "/joints");
        for (std::size_t j = 0; j < joints->size(); ++j) {
          const ObjectReader jr((*joints)[j], Child("/model/actuator/joints", j),
                                {"motor_inertia", "stiffness", "preload", "motor"});
          if (const auto jm = jr.OptionalNumber("motor_inertia", "kg·m²")) {
            Expect(*jm >= 0.0, jr.PathOf("motor_inertia"), "a motor inertia >= 0 kg·m²",
                   FormatNumber(*jm));
          }
        }
      }
    }
    h.model = *model;
  }
  if (const auto tolerance = r.OptionalNumber("model_tolerance", "")) {
    Expect(*tolerance > 0.0 && *tolerance <= 1.0, "/model_tolerance",
           "a relative tolerance per model parameter in (0, 1]", FormatNumber(*tolerance));
    h.model_tolerance = *tolerance;
  }
  return h;
}

Heartbeat ReadHeartbeat(const json& document) {
  const ObjectReader r(document, "", {"type", "state", "execution"});
  Heartbeat b;
  const bool running = ReadChoice(r.Require("state"), "/state", {"idle", "running"}) == 1;
  b.state = running ? "running" : "idle";
  if (running) {
    b.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  } else if (r.Find("execution") != nullptr) {
    Fail("invalid_value", "/execution",
         "/execution: an idle driver runs no execution; leave \"execution\" out");
  }
  return b;
}

Accepted ReadAccepted(const json& document) {
  const ObjectReader r(document, "", {"type", "execution", "stiffness_mismatch"});
  Accepted a;
  a.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  int joints = 0;
  std::string from;
  a.stiffness_mismatch =
      ReadPerJoint(r.Require("stiffness_mismatch"), "/stiffness_mismatch", "", &joints, &from);
  return a;
}

Refused ReadRefused(const json& document) {
  const ObjectReader r(document, "", {"type", "execution", "code", "reason"});
  Refused f;
  f.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  const json& code = r.Require("code");
  ReadChoice(code, "/code", {"joint_count", "springs", "limits", "model", "busy", "invalid"});
  f.code = code.get<std::string>();
  f.reason = ReadText(r.Require("reason"), "/reason");
  return f;
}

Telemetry ReadTelemetry(const json& document) {
  const ObjectReader r(
      document, "",
      {"type", "execution", "t", "q", "theta", "current", "q_d", "theta_d", "tau_d", "tau"});
  Telemetry m;
  m.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  const json& t = ReadArray(r.Require("t"), "/t");
  Expect(!t.empty(), "/t", "at least 1 sample", "an empty array");
  if (t.size() > static_cast<std::size_t>(kMaxTelemetrySamples)) {
    FailTooLarge("/t", kMaxTelemetrySamples, "samples per batch", t.size());
  }
  m.t = ReadNumbers(t, "/t", "s", true);
  for (std::size_t k = 1; k < m.t.size(); ++k) {
    Expect(m.t[k] > m.t[k - 1], Child("/t", k),
           "a time after the previous sample's (" + FormatNumber(m.t[k - 1]) + " s)",
           FormatNumber(m.t[k]));
  }
  Shape shape;
  shape.samples = m.t.size();
  shape.samples_from = "/t";
  m.q = ReadSampleRows(r.Require("q"), "/q", "rad", &shape);
  m.theta = ReadSampleRows(r.Require("theta"), "/theta", "rad", &shape);
  m.current = ReadSampleRows(r.Require("current"), "/current", "A", &shape);
  if (const json* v = r.Find("q_d")) m.q_d = ReadSampleRows(*v, "/q_d", "rad", &shape);
  if (const json* v = r.Find("theta_d")) m.theta_d = ReadSampleRows(*v, "/theta_d", "rad", &shape);
  if (const json* v = r.Find("tau_d")) m.tau_d = ReadSampleRows(*v, "/tau_d", "N·m", &shape);
  if (const json* v = r.Find("tau")) m.tau = ReadSampleRows(*v, "/tau", "N·m", &shape);
  return m;
}

Report ReadReport(const json& document) {
  const ObjectReader r(
      document, "",
      {"type", "execution", "cycles", "measured", "i_rms", "tracking_error", "waypoint_distance"});
  Report m;
  m.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  m.cycles = RequireIntegerIn(r, "cycles", 0, kMaxCycles,
                              "a number of cycles in [0, " + std::to_string(kMaxCycles) + "]");
  m.measured = ReadIndices(r.Require("measured"), "/measured");
  int joints = 0;
  std::string from;
  m.i_rms = ReadPerJoint(r.Require("i_rms"), "/i_rms", "A", &joints, &from);
  m.tracking_error =
      ReadPerJoint(r.Require("tracking_error"), "/tracking_error", "rad", &joints, &from);
  if (const json* distance = r.Find("waypoint_distance")) {
    ReadArray(*distance, "/waypoint_distance");
    if (distance->size() > static_cast<std::size_t>(kMaxWaypoints)) {
      FailTooLarge("/waypoint_distance", kMaxWaypoints, "waypoints", distance->size());
    }
    m.waypoint_distance = ReadNumbers(*distance, "/waypoint_distance", "m", true);
  }
  return m;
}

template <typename T>
T ReadEnd(const json& document) {
  const ObjectReader r(document, "", {"type", "execution", "reason"});
  T m;
  m.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  m.reason = ReadText(r.Require("reason"), "/reason");
  return m;
}

// ---- daemon -> driver ----------------------------------------------------------------------

Welcome ReadWelcome(const json& document) {
  Welcome w;
  w.protocol = ReadProtocol(document);
  const ObjectReader r(document, "", {"type", "protocol", "heartbeat_s"});
  w.heartbeat_s = r.RequireNumber("heartbeat_s", "s");
  Expect(w.heartbeat_s >= kMinHeartbeat && w.heartbeat_s <= kMaxHeartbeat, "/heartbeat_s",
         "a heartbeat interval in [" + FormatNumber(kMinHeartbeat) + ", " +
             FormatNumber(kMaxHeartbeat) + "] s",
         FormatNumber(w.heartbeat_s));
  return w;
}

Rejected ReadRejected(const json& document) {
  const ObjectReader r(document, "", {"type", "code", "reason"});
  Rejected m;
  const json& code = r.Require("code");
  ReadChoice(code, "/code", {"duplicate_name", "invalid_hello", "protocol_version"});
  m.code = code.get<std::string>();
  m.reason = ReadText(r.Require("reason"), "/reason");
  return m;
}

Dispatch ReadDispatch(const json& document) {
  const ObjectReader r(
      document, "",
      {"type", "execution", "job", "cycles", "period", "rate_hz", "actuator", "theta", "q", "tau",
       "springs", "waypoints", "predicted", "robot", "motors", "motor_inertia", "spring_set"});
  Dispatch d;
  d.execution = ReadId(r.Require("execution"), "/execution", "an execution id");
  d.job = ReadId(r.Require("job"), "/job", "a job id");
  d.cycles = RequireIntegerIn(r, "cycles", 1, kMaxCycles,
                              "a number of cycles in [1, " + std::to_string(kMaxCycles) + "]");
  d.period = RequirePositive(r, "period", "s", "a period > 0 s");
  d.rate_hz = RequirePositive(r, "rate_hz", "Hz", "a rate > 0 Hz");
  const bool pea = ReadChoice(r.Require("actuator"), "/actuator", {"sea", "pea"}) == 1;
  d.actuator = pea ? "pea" : "sea";

  Shape shape;
  shape.min_samples = kMinReferenceSamples;
  shape.max_samples = kMaxReferenceSamples;
  shape.min_hint = " of one period";
  d.theta = ReadSampleRows(r.Require("theta"), "/theta", "rad", &shape);
  const double rate = static_cast<double>(shape.samples) / d.period;
  Expect(std::fabs(d.rate_hz - rate) <= kRateTolerance * rate, "/rate_hz",
         "the rate of the samples, N / period = " + std::to_string(shape.samples) + " / " +
             FormatNumber(d.period) + " s = " + FormatNumber(rate) + " Hz (to a relative " +
             FormatNumber(kRateTolerance) + ")",
         FormatNumber(d.rate_hz));
  d.q = ReadSampleRows(r.Require("q"), "/q", "rad", &shape);
  d.tau = ReadSampleRows(r.Require("tau"), "/tau", "N·m", &shape);
  const int joints = shape.joints;
  d.springs = ReadSprings(r.Require("springs"), "/springs", joints, "/theta", pea);
  if (const json* waypoints = r.Find("waypoints")) {
    d.waypoints = ReadWaypoints(*waypoints, "/waypoints", d.period);
  }
  d.predicted = ReadIndices(r.Require("predicted"), "/predicted");
  CheckRobot(r.Require("robot"), "/robot", joints, "/theta");
  d.robot = r.Require("robot");
  CheckMotors(r.Require("motors"), "/motors", joints, "/theta");
  d.motors = r.Require("motors");
  int inertia_joints = joints;
  std::string from = "/theta";
  d.motor_inertia =
      ReadPerJoint(r.Require("motor_inertia"), "/motor_inertia", "kg·m²", &inertia_joints, &from);
  if (const json* set = r.Find("spring_set")) {
    ReadChoice(*set, "/spring_set",
               {"optimal", "rigid", "stiffness_min", "stiffness_max", "catalogue", "custom"});
    d.spring_set = set->get<std::string>();
  }
  return d;
}

Abort ReadAbort(const json& document) { return ReadEnd<Abort>(document); }

// ---- framing -------------------------------------------------------------------------------

// The text of one frame as a JSON object, checked for size and depth, and its "type".
json ReadFrame(const std::string& text) {
  if (text.size() > kMaxFrameBytes) {
    Fail("too_large", "",
         "the message: expected at most " + std::to_string(kMaxFrameBytes) + " bytes, got " +
             std::to_string(text.size()));
  }
  json document;
  if (auto error = detail::ParseJsonText(text, &document)) throw Failure{std::move(*error)};
  if (!document.is_object()) {
    Fail("type_error", "", "the message: expected an object, got " + Describe(document));
  }
  if (detail::DeeperThan(document, kMaxMessageDepth)) {
    Fail("too_large", "",
         "the message: objects and arrays nest deeper than " + std::to_string(kMaxMessageDepth) +
             " levels");
  }
  return document;
}

int ReadType(const json& document, std::initializer_list<const char*> types) {
  const auto it = document.find("type");
  if (it == document.end()) {
    Fail("missing_field", "/type", "/type: required field \"type\" is missing");
  }
  return ReadChoice(*it, "/type", types);
}

}  // namespace

Parsed<DriverMessage> ParseDriverMessage(const std::string& text) {
  return Guard<DriverMessage>([&]() -> DriverMessage {
    const json document = ReadFrame(text);
    switch (ReadType(
        document, {"hello", "heartbeat", "accepted", "refused", "telemetry", "report", "failed"})) {
      case 0:
        return ReadHello(document);
      case 1:
        return ReadHeartbeat(document);
      case 2:
        return ReadAccepted(document);
      case 3:
        return ReadRefused(document);
      case 4:
        return ReadTelemetry(document);
      case 5:
        return ReadReport(document);
      default:
        return ReadEnd<Failed>(document);
    }
  });
}

Parsed<DaemonMessage> ParseDaemonMessage(const std::string& text) {
  return Guard<DaemonMessage>([&]() -> DaemonMessage {
    const json document = ReadFrame(text);
    switch (ReadType(document, {"welcome", "rejected", "dispatch", "abort"})) {
      case 0:
        return ReadWelcome(document);
      case 1:
        return ReadRejected(document);
      case 2:
        return ReadDispatch(document);
      default:
        return ReadAbort(document);
    }
  });
}

}  // namespace springtune::proto::driver
