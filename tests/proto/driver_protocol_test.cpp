// The arm-driver protocol (driver_protocol.hpp, proto/DRIVERS.md): every message type survives
// Serialize -> Parse unchanged; a table of broken messages, each answered with its code and
// JSON pointer (every row starts from a valid message and breaks one thing, so a row that fails
// for an earlier, unrelated reason fails on its path); and the dispatch of the real results of
// three examples, solved in-process, with its waypoints checked against the forward kinematics
// of the reference at their times.
#include "springtune/proto/driver_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <fstream>
#include <functional>
#include <iterator>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto::driver {
namespace {

using nlohmann::json;

// ---- valid messages of every type ----------------------------------------------------------

std::vector<double> Ramp(std::size_t n, double start, double step) {
  std::vector<double> v;
  for (std::size_t k = 0; k < n; ++k) v.push_back(start + step * static_cast<double>(k));
  return v;
}

Hello SampleHello() {
  Hello h;
  h.name = "lab-arm_2.left";
  h.joints = 2;
  h.actuator = "pea";
  InstalledSpring preloaded;
  preloaded.stiffness = 0.37;
  preloaded.preload = 1.25;
  InstalledSpring rigid;
  rigid.rigid = true;
  h.springs = {preloaded, rigid};
  JointLimits first;
  first.torque = 2.5;
  first.speed = 12.0;
  first.position_min = -3.0;
  first.position_max = 3.0;
  h.limits = {first, JointLimits{}};
  h.adjustable_springs = true;
  h.spring_tolerance = 0.05;
  h.software = "springtune-sim-arm 0.1.0 \xC2\xB7 test";
  return h;
}

Heartbeat SampleHeartbeat() { return Heartbeat{"running", "0123456789abcdef0123456789abcdef"}; }

Accepted SampleAccepted() { return Accepted{"exec-1", {0.0, 0.031}}; }

Refused SampleRefused() {
  return Refused{"exec-1", "springs", "joint 1: installed 0.5 N·m/rad, wanted 0.19"};
}

Telemetry SampleTelemetry() {
  Telemetry m;
  m.execution = "exec-1";
  m.t = Ramp(5, 0.001, 0.001);
  m.q = {Ramp(5, 1.5, 0.01), Ramp(5, 0.1, -0.02)};
  m.theta = {Ramp(5, 1.49, 0.01), Ramp(5, 0.11, -0.02)};
  m.current = {Ramp(5, -0.3, 0.1), Ramp(5, 0.2, 0.0)};
  return m;
}

Report SampleReport() {
  Report m;
  m.execution = "exec-1";
  m.cycles = 10;
  m.measured = {{"J1", 0.1041}, {"J2", 0.0846}, {"JT", nullptr}};
  m.i_rms = {0.52, 0.11};
  m.tracking_error = {1e-4, 3.5e-4};
  m.waypoint_distance = {2e-4, 1e-3};
  return m;
}

Failed SampleFailed() { return Failed{"exec-1", "joint 0 hit its torque bound at t = 3.2 s"}; }

Welcome SampleWelcome() { return Welcome{kProtocolVersion, 0.5}; }

Rejected SampleRejected() {
  return Rejected{"duplicate_name", "a driver named lab-arm is already connected"};
}

json SampleRobot() {
  return json::parse(R"({"plane": "vertical", "links": [
      {"length": 0.1, "mass": 0.2, "com": 0.05, "inertia": 0.00017, "damping": 0.01},
      {"length": 0.1, "mass": 0.2, "com": 0.05, "inertia": 0.00017, "damping": 0.01}]})");
}

Dispatch SampleDispatch() {
  Dispatch d;
  d.execution = "exec-1";
  d.job = "0123456789abcdef0123456789abcdef";
  d.cycles = 20;
  d.period = 1.3962634015954636;
  d.rate_hz = 24.0 / d.period;
  d.actuator = "sea";
  d.q = {Ramp(24, 1.5, 0.05), Ramp(24, 0.1, -0.1)};
  d.theta = {Ramp(24, 1.45, 0.05), Ramp(24, 0.12, -0.1)};
  d.tau = {Ramp(24, -0.2, 0.05), Ramp(24, 0.01, 0.002)};
  InstalledSpring k0;
  k0.stiffness = 0.19;
  InstalledSpring k1;
  k1.rigid = true;
  d.springs = {k0, k1};
  d.waypoints = {Waypoint{0.0, 0.1125, 0.069}, Waypoint{0.698, -0.1017, 0.0842}};
  d.predicted = {{"J1", 0.104}, {"J2", 0.0845}, {"JT", 0.34}};
  d.robot = SampleRobot();
  d.motors = json::array(
      {json::parse(
           R"({"resistance": 3.69, "torque_constant": 0.0184, "gear_ratio": 186, "recovery": 0})"),
       nullptr});
  d.motor_inertia = {0.05, 0.0025};
  return d;
}

Abort SampleAbort() { return Abort{"exec-1", "stopped by the operator"}; }

// ---- equality, field by field --------------------------------------------------------------

bool Same(const InstalledSpring& a, const InstalledSpring& b) {
  return a.stiffness == b.stiffness && a.preload == b.preload && a.rigid == b.rigid;
}

bool Same(const std::vector<InstalledSpring>& a, const std::vector<InstalledSpring>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!Same(a[i], b[i])) return false;
  }
  return true;
}

bool Same(const JointLimits& a, const JointLimits& b) {
  return a.torque == b.torque && a.speed == b.speed && a.position_min == b.position_min &&
         a.position_max == b.position_max;
}

bool Same(const Hello& a, const Hello& b) {
  if (a.limits.size() != b.limits.size()) return false;
  for (std::size_t i = 0; i < a.limits.size(); ++i) {
    if (!Same(a.limits[i], b.limits[i])) return false;
  }
  return a.protocol == b.protocol && a.name == b.name && a.joints == b.joints &&
         a.actuator == b.actuator && Same(a.springs, b.springs) &&
         a.adjustable_springs == b.adjustable_springs && a.spring_tolerance == b.spring_tolerance &&
         a.software == b.software;
}

bool Same(const Heartbeat& a, const Heartbeat& b) {
  return a.state == b.state && a.execution == b.execution;
}

bool Same(const Accepted& a, const Accepted& b) {
  return a.execution == b.execution && a.stiffness_mismatch == b.stiffness_mismatch;
}

bool Same(const Refused& a, const Refused& b) {
  return a.execution == b.execution && a.code == b.code && a.reason == b.reason;
}

bool Same(const Telemetry& a, const Telemetry& b) {
  return a.execution == b.execution && a.t == b.t && a.q == b.q && a.theta == b.theta &&
         a.current == b.current;
}

bool Same(const Report& a, const Report& b) {
  return a.execution == b.execution && a.cycles == b.cycles && a.measured == b.measured &&
         a.i_rms == b.i_rms && a.tracking_error == b.tracking_error &&
         a.waypoint_distance == b.waypoint_distance;
}

bool Same(const Failed& a, const Failed& b) {
  return a.execution == b.execution && a.reason == b.reason;
}

bool Same(const Welcome& a, const Welcome& b) {
  return a.protocol == b.protocol && a.heartbeat_s == b.heartbeat_s;
}

bool Same(const Rejected& a, const Rejected& b) { return a.code == b.code && a.reason == b.reason; }

bool Same(const Dispatch& a, const Dispatch& b) {
  if (a.waypoints.size() != b.waypoints.size()) return false;
  for (std::size_t i = 0; i < a.waypoints.size(); ++i) {
    const Waypoint& u = a.waypoints[i];
    const Waypoint& v = b.waypoints[i];
    if (u.time != v.time || u.x != v.x || u.y != v.y) return false;
  }
  return a.execution == b.execution && a.job == b.job && a.cycles == b.cycles &&
         a.period == b.period && a.rate_hz == b.rate_hz && a.actuator == b.actuator &&
         a.theta == b.theta && a.q == b.q && a.tau == b.tau && Same(a.springs, b.springs) &&
         a.predicted == b.predicted && a.robot == b.robot && a.motors == b.motors &&
         a.motor_inertia == b.motor_inertia;
}

bool Same(const Abort& a, const Abort& b) {
  return a.execution == b.execution && a.reason == b.reason;
}

template <typename Variant>
bool SameMessage(const Variant& a, const Variant& b) {
  if (a.index() != b.index()) return false;
  return std::visit([&](const auto& m) { return Same(m, std::get<std::decay_t<decltype(m)>>(b)); },
                    a);
}

// ---- round trips ---------------------------------------------------------------------------

std::vector<DriverMessage> DriverMessages() {
  Hello minimal;
  minimal.name = "a";
  minimal.joints = 1;
  minimal.actuator = "sea";
  minimal.springs = {InstalledSpring{0.8, std::nullopt, false}};
  Report bare = SampleReport();
  bare.waypoint_distance.clear();
  return {SampleHello(),         minimal,          SampleHeartbeat(),
          Heartbeat{"idle", ""}, SampleAccepted(), SampleRefused(),
          SampleTelemetry(),     SampleReport(),   bare,
          SampleFailed()};
}

std::vector<DaemonMessage> DaemonMessages() {
  Dispatch bare = SampleDispatch();
  bare.waypoints.clear();
  bare.actuator = "pea";
  bare.springs[0].preload = -0.4;
  bare.springs[1] = InstalledSpring{0.0, std::nullopt, false};  // a PEA may have K = 0
  return {SampleWelcome(), SampleRejected(), SampleDispatch(), bare, SampleAbort()};
}

TEST(DriverProtocolTest, EveryDriverMessageRoundTrips) {
  for (const DriverMessage& m : DriverMessages()) {
    const std::string text = Serialize(m);
    const Parsed<DriverMessage> parsed = ParseDriverMessage(text);
    ASSERT_TRUE(parsed.ok()) << TypeOf(m) << ": " << parsed.error->message << "\n" << text;
    EXPECT_FALSE(parsed.error.has_value());
    EXPECT_STREQ(TypeOf(*parsed.message), TypeOf(m));
    EXPECT_TRUE(SameMessage(m, *parsed.message)) << text;
    EXPECT_EQ(Serialize(*parsed.message), text);
    EXPECT_EQ(json::parse(text).at("type"), TypeOf(m));
  }
}

TEST(DriverProtocolTest, EveryDaemonMessageRoundTrips) {
  for (const DaemonMessage& m : DaemonMessages()) {
    const std::string text = Serialize(m);
    const Parsed<DaemonMessage> parsed = ParseDaemonMessage(text);
    ASSERT_TRUE(parsed.ok()) << TypeOf(m) << ": " << parsed.error->message << "\n" << text;
    EXPECT_STREQ(TypeOf(*parsed.message), TypeOf(m));
    EXPECT_TRUE(SameMessage(m, *parsed.message)) << text;
    EXPECT_EQ(Serialize(*parsed.message), text);
  }
}

TEST(DriverProtocolTest, TypeNames) {
  const std::vector<std::string> driver = {"hello",    "hello",   "heartbeat", "heartbeat",
                                           "accepted", "refused", "telemetry", "report",
                                           "report",   "failed"};
  const std::vector<DriverMessage> messages = DriverMessages();
  ASSERT_EQ(messages.size(), driver.size());
  for (std::size_t i = 0; i < messages.size(); ++i) EXPECT_EQ(TypeOf(messages[i]), driver[i]);
  EXPECT_STREQ(TypeOf(DaemonMessage{Welcome{}}), "welcome");
  EXPECT_STREQ(TypeOf(DaemonMessage{Rejected{}}), "rejected");
  EXPECT_STREQ(TypeOf(DaemonMessage{Dispatch{}}), "dispatch");
  EXPECT_STREQ(TypeOf(DaemonMessage{Abort{}}), "abort");
}

TEST(DriverProtocolTest, EmptyOptionalFieldsAreLeftOut) {
  const json minimal = json::parse(Serialize(DriverMessages()[1]));
  for (const char* key : {"limits", "software", "adjustable_springs"}) {
    EXPECT_FALSE(minimal.contains(key)) << key;
  }
  EXPECT_FALSE(minimal["springs"][0].contains("preload"));
  EXPECT_FALSE(minimal["springs"][0].contains("rigid"));
  EXPECT_FALSE(json::parse(Serialize(Heartbeat{"idle", ""})).contains("execution"));
  Report bare = SampleReport();
  bare.waypoint_distance.clear();
  EXPECT_FALSE(json::parse(Serialize(bare)).contains("waypoint_distance"));
  Dispatch d = SampleDispatch();
  d.waypoints.clear();
  const json dispatch = json::parse(Serialize(d));
  EXPECT_FALSE(dispatch.contains("waypoints"));
  // A rigid joint is {"rigid": true}: no stiffness, no preload.
  EXPECT_EQ(dispatch["springs"][1], json({{"rigid", true}}));
}

TEST(DriverProtocolTest, DefaultsOfLeftOutFields) {
  const Parsed<DriverMessage> parsed = ParseDriverMessage(
      R"({"type": "hello", "protocol": 1, "name": "x", "joints": 1, "actuator": "sea",
          "springs": [{"stiffness": 1}]})");
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const Hello& h = std::get<Hello>(*parsed.message);
  EXPECT_TRUE(h.limits.empty());
  EXPECT_FALSE(h.adjustable_springs);
  EXPECT_EQ(h.spring_tolerance, 0.1);
  EXPECT_TRUE(h.software.empty());
  // Empty limits are the same as none.
  EXPECT_TRUE(ParseDriverMessage(R"({"type": "hello", "protocol": 1, "name": "x", "joints": 1,
      "actuator": "sea", "springs": [{"stiffness": 1}], "limits": []})")
                  .ok());
}

// ---- invalid messages ----------------------------------------------------------------------

enum class Side { kDriver, kDaemon };

struct InvalidCase {
  const char* name;
  Side side;  // who sent it: which parser reads it
  std::function<std::string()> text;
  const char* code;
  const char* path;
};

void PrintTo(const InvalidCase& c, std::ostream* os) { *os << c.name; }

json AsJson(const DriverMessage& m) { return json::parse(Serialize(m)); }
json AsJson(const DaemonMessage& m) { return json::parse(Serialize(m)); }

template <typename Message>
std::function<std::string()> Edit(Message (*base)(), const std::function<void(json&)>& edit) {
  return [base, edit] {
    json doc = AsJson(base());
    edit(doc);
    return doc.dump();
  };
}

std::function<std::string()> Raw(const std::string& text) {
  return [text] { return text; };
}

const std::vector<InvalidCase>& Cases() {
  static const std::vector<InvalidCase> cases = {
      // Framing.
      {"NotJson", Side::kDriver, Raw(R"({"type": "hello",)"), "parse_error", ""},
      {"EmptyFrame", Side::kDaemon, Raw(""), "parse_error", ""},
      {"NumberBeyondDouble", Side::kDriver,
       Raw(R"({"type": "accepted", "execution": "e", "stiffness_mismatch": [1e999]})"),
       "invalid_value", "/stiffness_mismatch/0"},
      {"FrameTooLarge", Side::kDriver,
       [] { return "{\"type\": \"failed\", \"reason\": \"" + std::string(kMaxFrameBytes, 'x'); },
       "too_large", ""},
      {"NestedTooDeep", Side::kDaemon,
       [] {
         return R"({"type": "abort", "execution": "e", "reason": )" + std::string(12, '[') +
                std::string(12, ']') + "}";
       },
       "too_large", ""},
      {"MessageIsArray", Side::kDriver, Raw("[1, 2]"), "type_error", ""},
      {"TypeMissing", Side::kDriver, Edit(SampleFailed, [](json& m) { m.erase("type"); }),
       "missing_field", "/type"},
      {"TypeUnknown", Side::kDriver, Edit(SampleFailed, [](json& m) { m["type"] = "goodbye"; }),
       "invalid_value", "/type"},
      {"TypeIsNumber", Side::kDaemon, Edit(SampleAbort, [](json& m) { m["type"] = 3; }),
       "type_error", "/type"},
      {"DaemonTypeFromDriver", Side::kDriver, [] { return Serialize(SampleWelcome()); },
       "invalid_value", "/type"},
      {"DriverTypeFromDaemon", Side::kDaemon, [] { return Serialize(SampleHello()); },
       "invalid_value", "/type"},
      {"UnknownField", Side::kDriver, Edit(SampleHeartbeat, [](json& m) { m["stat"] = "idle"; }),
       "unknown_field", "/stat"},

      // hello
      {"HelloProtocolOther", Side::kDriver, Edit(SampleHello, [](json& m) { m["protocol"] = 2; }),
       "protocol_version", "/protocol"},
      {"HelloProtocolBeforeUnknownFields", Side::kDriver, Edit(SampleHello,
                                                               [](json& m) {
                                                                 m["protocol"] = 2;
                                                                 m["colour"] = "red";
                                                               }),
       "protocol_version", "/protocol"},
      {"HelloProtocolMissing", Side::kDriver, Edit(SampleHello, [](json& m) { m.erase("protocol"); }),
       "missing_field", "/protocol"},
      {"HelloProtocolFraction", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["protocol"] = 1.5; }), "type_error", "/protocol"},
      {"HelloNameWithSpace", Side::kDriver, Edit(SampleHello, [](json& m) { m["name"] = "a b"; }),
       "invalid_value", "/name"},
      {"HelloNameEmpty", Side::kDriver, Edit(SampleHello, [](json& m) { m["name"] = ""; }),
       "invalid_value", "/name"},
      {"HelloNameTooLong", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["name"] = std::string(65, 'a'); }), "too_large", "/name"},
      {"HelloNameMissing", Side::kDriver, Edit(SampleHello, [](json& m) { m.erase("name"); }),
       "missing_field", "/name"},
      {"HelloJointsZero", Side::kDriver, Edit(SampleHello, [](json& m) { m["joints"] = 0; }),
       "invalid_value", "/joints"},
      {"HelloJointsTooMany", Side::kDriver, Edit(SampleHello, [](json& m) { m["joints"] = 17; }),
       "too_large", "/joints"},
      {"HelloActuatorUnknown", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["actuator"] = "rigid"; }), "invalid_value", "/actuator"},
      {"HelloSpringsCount", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"].erase(1); }), "mismatch", "/springs"},
      {"HelloSpringStiffnessNegative", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][0]["stiffness"] = -1.0; }), "invalid_value",
       "/springs/0/stiffness"},
      {"HelloSpringStiffnessMissing", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][0].erase("stiffness"); }), "missing_field",
       "/springs/0/stiffness"},
      {"HelloSpringRigidWithStiffness", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][1]["stiffness"] = 0.5; }), "invalid_value",
       "/springs/1/stiffness"},
      {"HelloSpringRigidWithPreload", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][1]["preload"] = 0.5; }), "invalid_value",
       "/springs/1/preload"},
      {"HelloSpringRigidIsString", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][1]["rigid"] = "yes"; }), "type_error",
       "/springs/1/rigid"},
      {"HelloSeaSpringZero", Side::kDriver,
       Edit(SampleHello,
            [](json& m) {
              m["actuator"] = "sea";
              m["springs"][0].erase("preload");
              m["springs"][0]["stiffness"] = 0;
            }),
       "invalid_value", "/springs/0/stiffness"},
      {"HelloSeaSpringWithPreload", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["actuator"] = "sea"; }), "invalid_value",
       "/springs/0/preload"},
      {"HelloSpringTypo", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["springs"][0]["stifness"] = 1.0; }), "unknown_field",
       "/springs/0/stifness"},
      {"HelloLimitsCount", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["limits"].push_back(json::object()); }), "mismatch",
       "/limits"},
      {"HelloLimitTorqueZero", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["limits"][1]["torque"] = 0; }), "invalid_value",
       "/limits/1/torque"},
      {"HelloLimitPositionsReversed", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["limits"][0]["position_max"] = -3.5; }), "invalid_value",
       "/limits/0/position_max"},
      {"HelloToleranceZero", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["spring_tolerance"] = 0; }), "invalid_value",
       "/spring_tolerance"},
      {"HelloToleranceAboveOne", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["spring_tolerance"] = 1.5; }), "invalid_value",
       "/spring_tolerance"},
      {"HelloAdjustableIsNumber", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["adjustable_springs"] = 1; }), "type_error",
       "/adjustable_springs"},
      {"HelloSoftwareTooLong", Side::kDriver,
       Edit(SampleHello, [](json& m) { m["software"] = std::string(1001, 's'); }), "too_large",
       "/software"},

      // heartbeat
      {"HeartbeatStateUnknown", Side::kDriver,
       Edit(SampleHeartbeat, [](json& m) { m["state"] = "asleep"; }), "invalid_value", "/state"},
      {"HeartbeatRunningWithoutExecution", Side::kDriver,
       Edit(SampleHeartbeat, [](json& m) { m.erase("execution"); }), "missing_field",
       "/execution"},
      {"HeartbeatIdleWithExecution", Side::kDriver,
       Edit(SampleHeartbeat, [](json& m) { m["state"] = "idle"; }), "invalid_value", "/execution"},

      // accepted, refused
      {"AcceptedMismatchNegative", Side::kDriver,
       Edit(SampleAccepted, [](json& m) { m["stiffness_mismatch"][1] = -0.1; }), "invalid_value",
       "/stiffness_mismatch/1"},
      {"AcceptedMismatchEmpty", Side::kDriver,
       Edit(SampleAccepted, [](json& m) { m["stiffness_mismatch"] = json::array(); }),
       "invalid_value", "/stiffness_mismatch"},
      {"AcceptedExecutionIsSlashed", Side::kDriver,
       Edit(SampleAccepted, [](json& m) { m["execution"] = "../x"; }), "invalid_value",
       "/execution"},
      {"RefusedCodeUnknown", Side::kDriver,
       Edit(SampleRefused, [](json& m) { m["code"] = "tired"; }), "invalid_value", "/code"},
      {"RefusedReasonMissing", Side::kDriver,
       Edit(SampleRefused, [](json& m) { m.erase("reason"); }), "missing_field", "/reason"},

      // telemetry
      {"TelemetryEmpty", Side::kDriver,
       Edit(SampleTelemetry,
            [](json& m) {
              m["t"] = json::array();
              m["q"] = m["theta"] = m["current"] = json::array({json::array()});
            }),
       "invalid_value", "/t"},
      {"TelemetryTooMany", Side::kDriver,
       Edit(SampleTelemetry,
            [](json& m) { m["t"] = Ramp(kMaxTelemetrySamples + 1, 0.0, 1e-3); }),
       "too_large", "/t"},
      {"TelemetryTimeBackwards", Side::kDriver,
       Edit(SampleTelemetry, [](json& m) { m["t"][3] = 0.0015; }), "invalid_value", "/t/3"},
      {"TelemetryTimeNegative", Side::kDriver,
       Edit(SampleTelemetry, [](json& m) { m["t"][0] = -1.0; }), "invalid_value", "/t/0"},
      {"TelemetryRowShort", Side::kDriver,
       Edit(SampleTelemetry, [](json& m) { m["q"][1].erase(4); }), "mismatch", "/q/1"},
      {"TelemetryThetaJoints", Side::kDriver,
       Edit(SampleTelemetry, [](json& m) { m["theta"].erase(1); }), "mismatch", "/theta"},
      {"TelemetryCurrentIsString", Side::kDriver,
       Edit(SampleTelemetry, [](json& m) { m["current"][0][2] = "0.1"; }), "type_error",
       "/current/0/2"},

      // report, failed
      {"ReportCyclesNegative", Side::kDriver,
       Edit(SampleReport, [](json& m) { m["cycles"] = -1; }), "invalid_value", "/cycles"},
      {"ReportMeasuredMissingIndex", Side::kDriver,
       Edit(SampleReport, [](json& m) { m["measured"].erase("J2"); }), "missing_field",
       "/measured/J2"},
      {"ReportTrackingErrorJoints", Side::kDriver,
       Edit(SampleReport, [](json& m) { m["tracking_error"].push_back(0.0); }), "mismatch",
       "/tracking_error"},
      {"ReportIrmsNegative", Side::kDriver,
       Edit(SampleReport, [](json& m) { m["i_rms"][0] = -0.5; }), "invalid_value", "/i_rms/0"},
      {"FailedReasonIsNull", Side::kDriver,
       Edit(SampleFailed, [](json& m) { m["reason"] = nullptr; }), "type_error", "/reason"},

      // welcome, rejected, abort
      {"WelcomeProtocolOther", Side::kDaemon,
       Edit(SampleWelcome, [](json& m) { m["protocol"] = 0; }), "protocol_version", "/protocol"},
      {"WelcomeHeartbeatZero", Side::kDaemon,
       Edit(SampleWelcome, [](json& m) { m["heartbeat_s"] = 0; }), "invalid_value",
       "/heartbeat_s"},
      {"RejectedCodeUnknown", Side::kDaemon,
       Edit(SampleRejected, [](json& m) { m["code"] = "busy"; }), "invalid_value", "/code"},
      {"AbortExecutionMissing", Side::kDaemon,
       Edit(SampleAbort, [](json& m) { m.erase("execution"); }), "missing_field", "/execution"},

      // dispatch
      {"DispatchCyclesZero", Side::kDaemon, Edit(SampleDispatch, [](json& m) { m["cycles"] = 0; }),
       "invalid_value", "/cycles"},
      {"DispatchCyclesTooMany", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["cycles"] = kMaxCycles + 1; }), "invalid_value",
       "/cycles"},
      {"DispatchPeriodNegative", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["period"] = -1.0; }), "invalid_value", "/period"},
      {"DispatchRateOff", Side::kDaemon,
       Edit(SampleDispatch,
            [](json& m) { m["rate_hz"] = m["rate_hz"].get<double>() * (1.0 + 1e-8); }),
       "invalid_value", "/rate_hz"},
      {"DispatchTooFewSamples", Side::kDaemon,
       Edit(SampleDispatch,
            [](json& m) {
              for (const char* key : {"theta", "q", "tau"}) {
                for (json& row : m[key]) row = {row[0], row[1], row[2]};
              }
              m["rate_hz"] = 3.0 / m["period"].get<double>();
            }),
       "invalid_value", "/theta/0"},
      {"DispatchNoJoints", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["theta"] = json::array(); }), "invalid_value",
       "/theta"},
      {"DispatchThetaNotFinite", Side::kDaemon,
       [] {
         json m = AsJson(SampleDispatch());
         m["theta"][0][17] = "@";
         std::string text = m.dump();
         text.replace(text.find("\"@\""), 3, "-1e400");
         return text;
       },
       "invalid_value", "/theta/0/17"},
      {"DispatchQJoints", Side::kDaemon, Edit(SampleDispatch, [](json& m) { m["q"].erase(0); }),
       "mismatch", "/q"},
      {"DispatchTauRowLength", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["tau"][1].push_back(0.0); }), "mismatch", "/tau/1"},
      {"DispatchSpringsCount", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["springs"].push_back({{"stiffness", 1.0}}); }),
       "mismatch", "/springs"},
      {"DispatchSpringStiffnessString", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["springs"][0]["stiffness"] = "stiff"; }), "type_error",
       "/springs/0/stiffness"},
      {"DispatchWaypointTimeAtPeriod", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["waypoints"][1]["time"] = m["period"]; }),
       "invalid_value", "/waypoints/1/time"},
      {"DispatchWaypointPointFour", Side::kDaemon,
       Edit(SampleDispatch,
            [](json& m) {
              m["waypoints"][0]["point"].push_back(0.0);  // [x, y, z] is a URDF robot's
              m["waypoints"][0]["point"].push_back(0.0);
            }),
       "invalid_value", "/waypoints/0/point"},
      {"DispatchPredictedIsArray", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["predicted"] = json::array(); }), "type_error",
       "/predicted"},
      {"DispatchRobotLinks", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["robot"]["links"].erase(1); }), "mismatch",
       "/robot/links"},
      {"DispatchRobotLengthZero", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["robot"]["links"][1]["length"] = 0; }),
       "invalid_value", "/robot/links/1/length"},
      {"DispatchMotorRecovery", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["motors"][0]["recovery"] = 1.5; }), "invalid_value",
       "/motors/0/recovery"},
      {"DispatchMotorInertiaNegative", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m["motor_inertia"][1] = -0.01; }), "invalid_value",
       "/motor_inertia/1"},
      {"DispatchMotorInertiaMissing", Side::kDaemon,
       Edit(SampleDispatch, [](json& m) { m.erase("motor_inertia"); }), "missing_field",
       "/motor_inertia"},
  };
  return cases;
}

class InvalidMessageTest : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(InvalidMessageTest, AnswersWithCodeAndPath) {
  const InvalidCase& c = GetParam();
  const std::string text = c.text();
  std::optional<Error> error;
  if (c.side == Side::kDriver) {
    const Parsed<DriverMessage> parsed = ParseDriverMessage(text);
    ASSERT_FALSE(parsed.ok()) << "parsed although " << c.name;
    error = parsed.error;
  } else {
    const Parsed<DaemonMessage> parsed = ParseDaemonMessage(text);
    ASSERT_FALSE(parsed.ok()) << "parsed although " << c.name;
    error = parsed.error;
  }
  ASSERT_TRUE(error.has_value());
  EXPECT_EQ(error->code, c.code) << error->message;
  EXPECT_EQ(error->path, c.path) << error->message;
  ASSERT_FALSE(error->message.empty());
  // The message starts with the field it is about.
  if (!error->path.empty()) {
    EXPECT_EQ(error->message.rfind(error->path, 0), 0u) << error->message;
  }
  EXPECT_NO_THROW(ErrorDocument(*error).dump());
}

INSTANTIATE_TEST_SUITE_P(Table, InvalidMessageTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<InvalidCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(InvalidMessageTableTest, HasAtLeastThirtyCases) { EXPECT_GE(Cases().size(), 30u); }

// Every row is a valid message with one thing broken: the unbroken ones parse.
TEST(InvalidMessageTableTest, TheBasesAreValid) {
  for (const DriverMessage& m : DriverMessages()) {
    EXPECT_TRUE(ParseDriverMessage(Serialize(m)).ok()) << TypeOf(m);
  }
  for (const DaemonMessage& m : DaemonMessages()) {
    EXPECT_TRUE(ParseDaemonMessage(Serialize(m)).ok()) << TypeOf(m);
  }
}

// ---- the dispatch of a job -----------------------------------------------------------------

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

struct Job {
  json task;
  json result;
};

Job Solve(const std::string& example) {
  Job job;
  const std::string text = ReadFile(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + example);
  job.task = json::parse(text);
  const ParsedTask parsed = ParseTask(text);
  EXPECT_TRUE(parsed.ok()) << example << ": " << parsed.error->message;
  if (!parsed.ok()) return job;
  const SolveOutcome outcome = SolveTask(*parsed.task);
  EXPECT_TRUE(outcome.result.has_value()) << example << ": " << outcome.error->message;
  if (outcome.result) job.result = *outcome.result;
  return job;
}

// physics.md §1, written out again here rather than borrowed from the code under test.
std::vector<double> Fk(const json& robot, const std::vector<double>& q) {
  double phi = 0.0, x = 0.0, y = 0.0;
  for (std::size_t j = 0; j < q.size(); ++j) {
    phi += q[j];
    const double l = robot["links"][j]["length"].get<double>();
    x += l * std::cos(phi);
    y += l * std::sin(phi);
  }
  return {x, y};
}

Parsed<Dispatch> DispatchOf(const Job& job) {
  return DispatchFromJob(job.task, job.result, "exec-7", "job-7", 12);
}

// The checks every dispatch of a job must pass.
void CheckDispatch(const Dispatch& d, const Job& job) {
  const json& task = job.task;
  const json& trajectory = job.result["trajectory"];
  const std::size_t joints = task["robot"]["links"].size();
  const std::size_t samples = task["output"]["samples"].get<std::size_t>();

  EXPECT_EQ(d.execution, "exec-7");
  EXPECT_EQ(d.job, "job-7");
  EXPECT_EQ(d.cycles, 12);
  EXPECT_EQ(d.actuator, task["actuator"]["type"]);
  EXPECT_EQ(d.period, trajectory["period"].get<double>());
  EXPECT_NEAR(d.rate_hz, static_cast<double>(samples) / d.period, 1e-12 * d.rate_hz);
  for (const auto* rows : {&d.theta, &d.q, &d.tau}) {
    EXPECT_EQ(rows->size(), joints);
    for (const std::vector<double>& row : *rows) EXPECT_EQ(row.size(), samples);
  }
  EXPECT_EQ(json(d.theta), trajectory["theta"]);
  EXPECT_EQ(json(d.q), trajectory["q"]);
  EXPECT_EQ(json(d.tau), trajectory["tau"]);

  EXPECT_EQ(d.springs.size(), joints);
  for (std::size_t j = 0; j < d.springs.size() && j < joints; ++j) {
    const json& k = job.result["stiffness"][j];
    EXPECT_EQ(d.springs[j].rigid, k.is_null());
    if (!k.is_null()) {
      EXPECT_EQ(d.springs[j].stiffness, k.get<double>());
    }
    const json& preload = job.result["preload"];
    if (preload.is_null()) {
      EXPECT_FALSE(d.springs[j].preload.has_value());
    } else {
      ASSERT_TRUE(d.springs[j].preload.has_value());
      EXPECT_EQ(*d.springs[j].preload, preload[j].get<double>());
    }
  }
  EXPECT_EQ(d.predicted, job.result["indices"]);
  EXPECT_EQ(d.robot, task["robot"]);
  ASSERT_EQ(d.motors.size(), joints);
  ASSERT_EQ(d.motor_inertia.size(), joints);
  for (std::size_t j = 0; j < joints; ++j) {
    EXPECT_EQ(d.motors[j], task["actuator"]["joints"][j].value("motor", json(nullptr)));
    EXPECT_EQ(d.motor_inertia[j], task["actuator"]["joints"][j]["motor_inertia"].get<double>());
  }

  // What the driver will get: the dispatch round-trips through the daemon -> driver parser.
  const Parsed<DaemonMessage> sent = ParseDaemonMessage(Serialize(d));
  EXPECT_TRUE(sent.ok()) << sent.error->message;
  if (sent.ok()) {
    EXPECT_TRUE(SameMessage(DaemonMessage{d}, *sent.message));
  }
}

// Waypoints lie at the end effector of the reference's q at their times, where the samples
// include those times (t[k] = k T / N).
void CheckWaypointsOnTheReference(const Dispatch& d, const Job& job) {
  const json& t = job.result["trajectory"]["t"];
  int checked = 0;
  for (const Waypoint& w : d.waypoints) {
    for (std::size_t k = 0; k < t.size(); ++k) {
      if (std::fabs(t[k].get<double>() - w.time) > 1e-12) continue;
      std::vector<double> q;
      for (const std::vector<double>& row : d.q) q.push_back(row[k]);
      const std::vector<double> p = Fk(d.robot, q);
      EXPECT_NEAR(p[0], w.x, 1e-6) << "waypoint at t = " << w.time;
      EXPECT_NEAR(p[1], w.y, 1e-6) << "waypoint at t = " << w.time;
      ++checked;
    }
  }
  EXPECT_EQ(checked, static_cast<int>(d.waypoints.size()));
}

TEST(DispatchFromJobTest, Table2Sea) {
  const Job job = Solve("table2_sea_j1.json");
  const Parsed<Dispatch> parsed = DispatchOf(job);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const Dispatch& d = *parsed.message;
  CheckDispatch(d, job);
  EXPECT_EQ(d.actuator, "sea");
  EXPECT_TRUE(d.waypoints.empty());  // a fourier task has none
  ASSERT_EQ(d.springs.size(), 2u);
  for (const InstalledSpring& s : d.springs) {
    EXPECT_FALSE(s.rigid);
    EXPECT_GE(s.stiffness, 0.05);
    EXPECT_LE(s.stiffness, 0.82);
    EXPECT_FALSE(s.preload.has_value());
  }
  EXPECT_GT(d.predicted["J1"].get<double>(), 0.0);
}

TEST(DispatchFromJobTest, PeaVertical) {
  const Job job = Solve("pea_vertical.json");
  const Parsed<Dispatch> parsed = DispatchOf(job);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const Dispatch& d = *parsed.message;
  CheckDispatch(d, job);
  EXPECT_EQ(d.actuator, "pea");
  EXPECT_TRUE(d.waypoints.empty());
  ASSERT_EQ(d.springs.size(), 2u);
  for (const InstalledSpring& s : d.springs) {
    EXPECT_FALSE(s.rigid);
    EXPECT_TRUE(s.preload.has_value());
  }
  EXPECT_EQ(d.theta, d.q);  // a PEA's motor drives the link directly
  EXPECT_EQ(d.robot["plane"], "vertical");
}

TEST(DispatchFromJobTest, PickAndPlaceCartesian) {
  const Job job = Solve("pick_and_place_cartesian.json");
  const Parsed<Dispatch> parsed = DispatchOf(job);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const Dispatch& d = *parsed.message;
  CheckDispatch(d, job);
  const json& waypoints = job.task["trajectory"]["optimize"]["waypoints"];
  ASSERT_EQ(d.waypoints.size(), waypoints.size());
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    // Cartesian waypoints come through unchanged.
    EXPECT_EQ(d.waypoints[i].time, waypoints[i]["time"].get<double>());
    EXPECT_EQ(d.waypoints[i].x, waypoints[i]["point"][0].get<double>());
    EXPECT_EQ(d.waypoints[i].y, waypoints[i]["point"][1].get<double>());
  }
  CheckWaypointsOnTheReference(d, job);
}

TEST(DispatchFromJobTest, JointSpaceWaypointsGoThroughForwardKinematics) {
  const Job job = Solve("table3_sea_j2_optimize.json");
  const Parsed<Dispatch> parsed = DispatchOf(job);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const Dispatch& d = *parsed.message;
  CheckDispatch(d, job);
  const json& waypoints = job.task["trajectory"]["optimize"]["waypoints"];
  ASSERT_EQ(d.waypoints.size(), waypoints.size());
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const std::vector<double> p = Fk(job.task["robot"], waypoints[i]["q"]);
    EXPECT_NEAR(d.waypoints[i].x, p[0], 1e-15);
    EXPECT_NEAR(d.waypoints[i].y, p[1], 1e-15);
  }
  CheckWaypointsOnTheReference(d, job);
}

TEST(DispatchFromJobTest, NullStiffnessIsRigid) {
  Job job = Solve("table2_sea_j1.json");
  job.result["stiffness"][1] = nullptr;
  const Parsed<Dispatch> parsed = DispatchFromJob(job.task, job.result, "e", "j", 1);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  EXPECT_FALSE(parsed.message->springs[0].rigid);
  EXPECT_TRUE(parsed.message->springs[1].rigid);
  EXPECT_EQ(parsed.message->springs[1].stiffness, 0.0);
}

// The daemon creates the execution once it knows the job can be dispatched, and fills it in.
TEST(DispatchFromJobTest, ExecutionMayBeFilledInLater) {
  const Job job = Solve("table2_sea_j1.json");
  Parsed<Dispatch> parsed = DispatchFromJob(job.task, job.result, "", "job-7", 3);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  EXPECT_TRUE(parsed.message->execution.empty());
  parsed.message->execution = "exec-8";
  EXPECT_TRUE(ParseDaemonMessage(Serialize(*parsed.message)).ok());
  // A job id is not optional.
  EXPECT_EQ(DispatchFromJob(job.task, job.result, "", "", 3).error->path, "/dispatch/job");
}

struct JobErrorCase {
  const char* name;
  std::function<void(Job&, int&)> edit;
  const char* code;
  const char* path;
};

void PrintTo(const JobErrorCase& c, std::ostream* os) { *os << c.name; }

const Job& Table2Job() {
  static const Job job = Solve("table2_sea_j1.json");
  return job;
}

class DispatchFromJobErrorTest : public ::testing::TestWithParam<JobErrorCase> {};

TEST_P(DispatchFromJobErrorTest, AnswersWithCodeAndPath) {
  const JobErrorCase& c = GetParam();
  Job job = Table2Job();
  int cycles = 5;
  c.edit(job, cycles);
  const Parsed<Dispatch> parsed = DispatchFromJob(job.task, job.result, "e", "j", cycles);
  ASSERT_FALSE(parsed.ok()) << "dispatched although " << c.name;
  EXPECT_EQ(parsed.error->code, c.code) << parsed.error->message;
  EXPECT_EQ(parsed.error->path, c.path) << parsed.error->message;
  EXPECT_EQ(parsed.error->message.rfind(parsed.error->path, 0), 0u) << parsed.error->message;
}

INSTANTIATE_TEST_SUITE_P(
    Table, DispatchFromJobErrorTest,
    ::testing::ValuesIn(std::vector<JobErrorCase>{
        {"NoTrajectory", [](Job& j, int&) { j.result.erase("trajectory"); }, "missing_field",
         "/result/trajectory"},
        {"ErrorDocument",
         [](Job& j, int&) {
           j.result = {{"error", {{"code", "infeasible"}}}};
         },
         "missing_field", "/result/trajectory"},
        {"TooFewSamples",
         [](Job& j, int&) {
           for (const char* key : {"theta", "q", "tau"}) {
             for (json& row : j.result["trajectory"][key]) row = {row[0], row[1]};
           }
         },
         "invalid_value", "/result/trajectory/theta/0"},
        {"SampleIsNull", [](Job& j, int&) { j.result["trajectory"]["tau"][1][7] = nullptr; },
         "type_error", "/result/trajectory/tau/1/7"},
        {"JointsDisagree", [](Job& j, int&) { j.result["trajectory"]["q"].erase(1); }, "mismatch",
         "/result/trajectory/q"},
        {"StiffnessCount", [](Job& j, int&) { j.result["stiffness"].erase(0); }, "mismatch",
         "/result/stiffness"},
        {"IndicesMissing", [](Job& j, int&) { j.result.erase("indices"); }, "missing_field",
         "/result/indices"},
        {"ActuatorDisagrees", [](Job& j, int&) { j.result["actuator"] = "pea"; }, "mismatch",
         "/result/actuator"},
        {"NoRobot", [](Job& j, int&) { j.task.erase("robot"); }, "missing_field", "/task/robot"},
        // Renamed members (issue 19): each is named, none is skipped or taken for a default.
        {"TaskMotorRenamed",
         [](Job& j, int&) {
           json& joint = j.task["actuator"]["joints"][0];
           joint["motor_model"] = joint["motor"];
           joint.erase("motor");
         },
         "unknown_field", "/task/actuator/joints/0/motor_model"},
        {"ResultActuatorRenamed",
         [](Job& j, int&) {
           j.result["actuator_type"] = j.result["actuator"];
           j.result.erase("actuator");
         },
         "missing_field", "/result/actuator"},
        {"ResultJointNamesRenamed",
         [](Job& j, int&) {
           j.result["joints"] = j.result["joint_names"];
           j.result.erase("joint_names");
         },
         "missing_field", "/result/joint_names"},
        {"ResultSavingsRenamed",
         [](Job& j, int&) {
           j.result["savings"] = j.result["savings_vs_rigid"];
           j.result.erase("savings_vs_rigid");
         },
         "missing_field", "/result/savings_vs_rigid"},
        {"ResultThetaRenamed",
         [](Job& j, int&) {
           json& trajectory = j.result["trajectory"];
           trajectory["motor_angle"] = trajectory["theta"];
           trajectory.erase("theta");
         },
         "missing_field", "/result/trajectory/theta"},
        {"ResultJointsDisagreeWithTask",
         [](Job& j, int&) {
           for (const char* key : {"theta", "q", "tau"}) j.result["trajectory"][key].erase(1);
           j.result["stiffness"].erase(1);
           for (json& entry : j.result["comparison"]) entry["stiffness"].erase(1);
           j.result["joint_names"].erase(1);
         },
         "mismatch", "/result/joint_names"},
        {"CyclesZero", [](Job&, int& cycles) { cycles = 0; }, "invalid_value", "/cycles"},
        // Caught by the final check, in the dispatch's own terms.
        {"SeaStiffnessZero", [](Job& j, int&) { j.result["stiffness"][0] = 0.0; }, "invalid_value",
         "/dispatch/springs/0/stiffness"},
    }),
    [](const ::testing::TestParamInfo<JobErrorCase>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace springtune::proto::driver
