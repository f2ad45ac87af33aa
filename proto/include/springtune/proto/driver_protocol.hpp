// The arm-driver protocol, version 1 (issue 5): the messages an arm driver and springtuned
// exchange over one WebSocket (`GET /v1/drivers/connect`, token of role `driver`), each a
// JSON text frame `{"type": ..., ...}`. Both sides parse every message they receive with the
// functions here, so a malformed message is refused with the same error document (code, path)
// wherever it arrives. The full description, field by field: proto/DRIVERS.md.
//
//   driver -> daemon                          daemon -> driver
//   hello      (first; name, joints, ...)     welcome   (hello accepted)
//   heartbeat  (every heartbeat_s)            rejected  (hello refused; then close)
//   accepted | refused  (to a dispatch)       dispatch  (run a job's motor reference)
//   telemetry  (batches while running)        abort     (stop the running execution)
//   report     (the execution's end)
//   failed     (the run broke off)
#pragma once

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "springtune/proto/error.hpp"

namespace springtune::proto::driver {

inline constexpr int kProtocolVersion = 1;

// Limits of the messages (proto/DRIVERS.md); exceeding a size limit is "too_large".
inline constexpr std::size_t kMaxFrameBytes = std::size_t{64} << 20;  // the text of one frame
inline constexpr int kMaxMessageDepth = 8;  // nesting of objects and arrays; messages use 4
inline constexpr int kMaxJoints = 16;
inline constexpr int kMaxIdLength = 64;      // names, execution and job ids: [A-Za-z0-9_.-]
inline constexpr int kMaxTextLength = 1000;  // reason, software: Unicode code points
inline constexpr int kMaxWaypoints = 100;    // as in a task

// Dispatch: samples of one period, cycles, and how closely rate_hz must equal N / period.
inline constexpr int kMinReferenceSamples = 4;
inline constexpr int kMaxReferenceSamples = 100000;  // the most a result carries
inline constexpr int kMaxCycles = 100000;
inline constexpr double kRateTolerance = 1e-9;  // relative

inline constexpr int kMaxTelemetrySamples = 100000;  // per batch

// The relative difference per model parameter (a link's length, mass, ...) within which the
// job's robot is taken for the arm's, unless the hello states another.
inline constexpr double kDefaultModelTolerance = 0.02;

// Welcome: the heartbeat interval, s.
inline constexpr double kMinHeartbeat = 0.01;
inline constexpr double kMaxHeartbeat = 3600.0;

struct InstalledSpring {
  double stiffness = 0.0;         // N·m/rad; 0 with rigid: true
  std::optional<double> preload;  // rad, PEA only
  bool rigid = false;             // no spring (a rigid joint)
};

struct JointLimits {
  std::optional<double> torque;                      // |τ| bound, N·m (link side)
  std::optional<double> speed;                       // |ω| bound, rad/s (motor, link side)
  std::optional<double> position_min, position_max;  // rad
};

struct Hello {
  int protocol = kProtocolVersion;
  std::string name;                      // [A-Za-z0-9_.-]{1,64}
  int joints = 0;                        // 1..16
  std::string actuator;                  // "sea" | "pea"
  std::vector<InstalledSpring> springs;  // one per joint
  std::vector<JointLimits> limits;       // one per joint, or empty
  bool adjustable_springs = false;       // the arm sets its springs to what a dispatch asks
  double spring_tolerance = 0.1;         // relative stiffness mismatch the arm accepts, (0, 1]
  std::string software;                  // free text, e.g. "springtune-sim-arm 0.1.0"
  // The arm as a task document expresses it (model_check.hpp): {"robot": the task's robot
  // block, "actuator": {"joints": [{"motor_inertia", "motor"}...]} (optional)}; null when the
  // arm does not say. A dispatch for another robot is refused "model" by daemon and SDK.
  nlohmann::json model;
  double model_tolerance = kDefaultModelTolerance;  // relative, per parameter, (0, 1]
};

struct Heartbeat {
  std::string state;      // "idle" | "running"
  std::string execution;  // the running one, empty when idle
};

struct Welcome {
  int protocol = kProtocolVersion;
  double heartbeat_s = 2.0;  // send a heartbeat this often; 3 missed = gone
};

struct Rejected {
  std::string code;  // "duplicate_name", "invalid_hello", "protocol_version"
  std::string reason;
};

// On the wire {"time": t, "point": [x, y]}, as a task's Cartesian waypoint.
struct Waypoint {
  double time = 0.0;                 // s in [0, period)
  double x = 0.0, y = 0.0, z = 0.0;  // the tip's point in the root frame, m
  bool spatial = false;              // [x, y, z] (a URDF robot) rather than [x, y] (planar)
};

// What a succeeded job asks the arm to run: one period of the motor reference, repeated.
struct Dispatch {
  std::string execution;
  std::string job;
  int cycles = 1;                          // 1..kMaxCycles
  double period = 0.0;                     // s
  double rate_hz = 0.0;                    // samples per second of the reference (N / period)
  std::string actuator;                    // "sea" | "pea"
  std::vector<std::vector<double>> theta;  // [joint][sample]: motor angle θ_d (= q for PEA)
  std::vector<std::vector<double>> q;      // [joint][sample]: link angle q_d, for monitoring
  std::vector<std::vector<double>> tau;    // [joint][sample]: motor torque, feed-forward
  std::vector<InstalledSpring> springs;    // what the job was optimised for
  std::vector<Waypoint> waypoints;         // the task's Cartesian points (may be empty)
  nlohmann::json predicted;                // {"J1", "J2", "JT"} (null where not computed)
  nlohmann::json robot;                    // the task's robot block, for a simulator
  nlohmann::json motors;                   // per joint the task's motor block or null
  std::vector<double> motor_inertia;       // per joint, kg·m²
  // Which springs this reference was planned for (POST /v1/jobs/{id}/dispatch "springs"):
  // "optimal", "rigid", "stiffness_min", "stiffness_max", "catalogue" or "custom".
  std::string spring_set = "optimal";
};

struct Accepted {
  std::string execution;
  std::vector<double> stiffness_mismatch;  // per joint |K_installed/K_wanted − 1| (0 if set)
};

struct Refused {
  std::string execution;
  std::string code;  // "joint_count", "springs", "limits", "model", "busy", "invalid"
  std::string reason;
};

struct Telemetry {
  std::string execution;
  std::vector<double> t;                     // s since the start of the run
  std::vector<std::vector<double>> q;        // [joint][sample]
  std::vector<std::vector<double>> theta;    // [joint][sample]
  std::vector<std::vector<double>> current;  // [joint][sample], A (motor side)
  // Optional, each empty or of the shape of q: the reference at the sample times (q_d, θ_d,
  // the feed-forward τ_d) and the measured motor torque τ (link side, N·m), so that desired
  // and measured can be overlaid.
  std::vector<std::vector<double>> q_d, theta_d, tau_d, tau;
};

struct Report {
  std::string execution;
  int cycles = 0;                         // cycles run
  nlohmann::json measured;                // {"J1", "J2", "JT"} per period at steady state
  std::vector<double> i_rms;              // per joint, A
  std::vector<double> tracking_error;     // per joint, RMS of q − q_d, rad
  std::vector<double> waypoint_distance;  // per waypoint, m
};

struct Failed {
  std::string execution;
  std::string reason;
};

struct Abort {
  std::string execution;
  std::string reason;
};

using DriverMessage = std::variant<Hello, Heartbeat, Accepted, Refused, Telemetry, Report, Failed>;
using DaemonMessage = std::variant<Welcome, Rejected, Dispatch, Abort>;

// A message, or the error that names the field to blame (JSON pointer in the message).
template <typename T>
struct Parsed {
  std::optional<T> message;
  std::optional<Error> error;
  bool ok() const { return message.has_value(); }
};

// Parse one frame's text. Never throws; every field is checked (types, ranges, array shapes:
// per-joint arrays have `joints` entries, sample arrays agree in length). The error's path is
// the JSON pointer of the field to blame within the message; codes as in proto/README.md, plus
// "protocol_version" (at /protocol of a hello or welcome of another version).
Parsed<DriverMessage> ParseDriverMessage(const std::string& text);
Parsed<DaemonMessage> ParseDaemonMessage(const std::string& text);

// Serialise (the inverse of the parsers: Parse(Serialize(m)) == m for every m that parses).
// Optional fields that are empty are left out. Serialize checks nothing: a message built by
// hand is checked by whoever receives it (or by parsing it back).
std::string Serialize(const DriverMessage& message);
std::string Serialize(const DaemonMessage& message);

// The type name of a message ("hello", "dispatch", ...).
const char* TypeOf(const DriverMessage& message);
const char* TypeOf(const DaemonMessage& message);

// The dispatch of a succeeded job: its task and result documents turned into the reference
// (the result's trajectory block), springs (stiffness, preload), waypoints (the task's
// Cartesian points; joint-space waypoints through forward kinematics), predictions (the
// result's indices) and model. An error when the documents lack what is needed, or when the
// dispatch would not pass ParseDaemonMessage (fewer than kMinReferenceSamples samples, more
// than kMaxJoints joints, a frame above kMaxFrameBytes). Its path points into a document
// {"task": task, "result": result, "cycles": cycles} ("/result/trajectory", "/cycles"); a
// failure of the final check points into the dispatch message ("/dispatch/theta/0").
// `execution` may be empty, for the caller to fill in once it knows the job can be dispatched;
// every other field is then final. Never throws.
Parsed<Dispatch> DispatchFromJob(const nlohmann::json& task, const nlohmann::json& result,
                                 const std::string& execution, const std::string& job, int cycles);

// Which springs a dispatch runs: the body's "springs" of POST /v1/jobs/{id}/dispatch.
struct SpringChoice {
  // "optimal" | "rigid" | "stiffness_min" | "stiffness_max" | "catalogue" | "custom"
  std::string set = "optimal";
  std::vector<InstalledSpring> custom;  // set == "custom": one per joint (checked with the job)
};

// `"optimal"`, `"rigid"`, `"stiffness_min"`, `"stiffness_max"`, `"catalogue"`, `[K, ...]`
// (a SEA: K > 0 N·m/rad, null for a rigid joint) or `[{"stiffness", "preload"}, ...]` (a PEA).
// Errors point at /springs. Never throws.
Parsed<SpringChoice> ReadSpringChoice(const nlohmann::json& value);

// The body of POST /v1/jobs/{id}/dispatch: {"driver": NAME, "cycles": N, "springs": S}.
struct DispatchRequest {
  std::string driver;    // a connected driver's name (the hub says whether it is)
  int cycles = 1;        // 1..kMaxCycles
  SpringChoice springs;  // "optimal" when absent
};

// Not JSON, or not an object: "parse_error" (no path). An unknown member: "unknown_field".
// `driver` absent: "missing_field"; not a non-empty string: "type_error". `cycles` not an
// integer: "type_error"; outside [1, kMaxCycles]: "invalid_value". `springs` as ReadSpringChoice.
// Every error's path is the member's pointer. Never throws.
Parsed<DispatchRequest> ReadDispatchRequest(const std::string& text);

// The dispatch of a job for the chosen springs. For "optimal" this is DispatchFromJob above;
// otherwise the springs are the result's comparison entry of that label (or the custom ones,
// one per joint of the job's actuator type), and the motor reference θ_d, the feed-forward τ
// and the predicted indices are recomputed for them on the job's link trajectory (the task's,
// or an optimize task's result `fourier`): θ = q + f/K, τ = a + b/K (physics.md §2), the
// indices at the result's integration samples. Errors of the choice point at /springs.
Parsed<Dispatch> DispatchFromJob(const nlohmann::json& task, const nlohmann::json& result,
                                 const std::string& execution, const std::string& job, int cycles,
                                 const SpringChoice& springs);

}  // namespace springtune::proto::driver
