// The driver's side of the arm-driver protocol (proto/DRIVERS.md) as a state machine without
// I/O: events in (the upgrade went through or was declined, a frame arrived, a timer fired, the
// arm's check or run ended, the program stops, the connection is gone), actions out (send a
// frame, start or cancel a timer, raise or lower the arm's `stop`, start an execution, tell the
// program, close or drop the connection). Every protocol decision of a connection lives here:
// hello first, welcome or rejection, the welcome timeout, heartbeats at a fixed rate, one
// dispatch at a time, aborts, what an unreadable daemon message gets, what is sent when an
// execution ends and when nothing may be. The Beast session (driver_session.cpp) only moves
// bytes and runs timers and threads for it, as in Beast's examples the session adapts and a
// pure part decides; the unit tests drive this class with messages alone.
//
// Not thread-safe: the session feeds it from the connection's thread and the execution thread
// under one lock, and queues the frames it answers under that lock too, so that a heartbeat is
// never queued saying "running" before its `accepted`, nor after its report. Private to the SDK.
#pragma once

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/dispatch_check.hpp"
#include "springtune/drivers/driver_client.hpp"
#include "springtune/drivers/driver_event.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers::detail {

using ProtocolClock = std::chrono::steady_clock;

// How a connection ended, for DriverClient's loop.
struct SessionEnd {
  bool welcomed = false;           // got as far as the welcome: the back-off starts over
  std::optional<RunResult> fatal;  // an end that retrying would not fix (rejected, 401, 403)
  std::string why;                 // for the log: "the daemon closed the connection", ...
};

// ---- the actions, carried out in the order given ----

// Queue one text frame. `telemetry`: subject to max_queued_telemetry_bytes (the session's
// bound of what waits to be written).
struct SendText {
  std::string text;
  bool telemetry = false;
};
// Tell the driver program (EventLog).
struct EmitEvent {
  DriverEvent event;
};
enum class ProtocolTimer { kWelcome, kHeartbeat };
// (Re)arm a timer; when it fires, feed OnWelcomeTimer or OnHeartbeatTimer.
struct StartTimer {
  ProtocolTimer timer = ProtocolTimer::kWelcome;
  ProtocolClock::time_point at;
};
struct CancelTimer {
  ProtocolTimer timer = ProtocolTimer::kWelcome;
};
// Set the `stop` that Arm::Run watches.
struct SetArmStop {
  bool stop = true;
};
// Run this dispatch on the execution thread: Arm::CheckDispatch, then feed OnCheckDone.
struct StartExecution {
  proto::driver::Dispatch dispatch;
};
// The answer to OnCheckDone when the arm is to run the dispatch now (Arm::Run, then OnRunDone).
struct RunArm {};
// Write what is queued, then a normal close; feed OnConnectionLost once it is done (or cut).
struct CloseConnection {
  std::string why;
};
// End the connection now: nothing queued is written any more.
struct DropConnection {
  std::string why;
};

using DriverAction = std::variant<SendText, EmitEvent, StartTimer, CancelTimer, SetArmStop,
                                  StartExecution, RunArm, CloseConnection, DropConnection>;
using DriverActions = std::vector<DriverAction>;

struct DriverProtocolSettings {
  std::string url;         // ws://HOST:PORT/v1/drivers/connect, as the events name it
  std::string hello_text;  // the hello, checked already (DriverClient::DescribeArm)
  double welcome_timeout_s = 10.0;
};

// "1.5 s": how the events write a duration.
std::string FormatSeconds(double seconds);

class DriverProtocolState {
 public:
  using Clock = ProtocolClock;

  explicit DriverProtocolState(DriverProtocolSettings settings);

  // ---- the connection (the connection's thread) ----

  // An attempt starts (before the TCP connect).
  DriverActions OnStart();
  // The WebSocket is up: the hello goes first.
  DriverActions OnUpgraded(Clock::time_point now);
  // The daemon answered the upgrade with HTTP `status` and this body (its error document).
  DriverActions OnUpgradeDeclined(unsigned status, const std::string& body);
  DriverActions OnText(const std::string& text, Clock::time_point now);
  DriverActions OnBinary(std::size_t bytes);
  DriverActions OnWelcomeTimer();
  DriverActions OnHeartbeatTimer(Clock::time_point now);
  // The connection ended or could not be made; `why` unless a reason was given before.
  DriverActions OnConnectionLost(const std::string& why);

  // ---- the program (any thread) ----

  // DriverClient::Stop(): a running execution gets `failed`, the connection a normal close.
  DriverActions OnStop();

  // ---- the execution (the execution thread, or the connection's for OnExecutionNotStarted) ----

  // The thread for StartExecution could not be made (`what` says why).
  DriverActions OnExecutionNotStarted(const std::string& execution, const std::string& what);
  // Arm::CheckDispatch answered (an exception of it already made a refusal "invalid").
  DriverActions OnCheckDone(const proto::driver::Dispatch& dispatch, CheckOutcome check);
  // A batch the arm pushed for `execution`: a SendText when it goes out, nothing when not.
  DriverActions OnTelemetry(const std::string& execution, proto::driver::Telemetry batch);
  // Arm::Run returned (an exception of it already made a failure).
  DriverActions OnRunDone(const std::string& execution, ExecutionReport result);

  const SessionEnd& end() const { return end_; }

 private:
  enum class Phase { kConnecting, kAwaitingWelcome, kWelcomed, kClosing, kDone };
  enum class End { kSent, kSuppressed, kClosed };

  // Frames may be queued from the upgrade until the connection is gone (a closing one too).
  bool Open() const {
    return phase_ == Phase::kAwaitingWelcome || phase_ == Phase::kWelcomed ||
           phase_ == Phase::kClosing;
  }

  void OnUnparsable(const std::string& text, const std::optional<proto::Error>& error,
                    DriverActions* out);
  void OnWelcome(const proto::driver::Welcome& welcome, Clock::time_point now, DriverActions* out);
  void OnRejected(const proto::driver::Rejected& rejected, DriverActions* out);
  void OnDispatch(proto::driver::Dispatch dispatch, DriverActions* out);
  void OnAbort(const proto::driver::Abort& abort, DriverActions* out);

  void EndAfterStop(const std::string& execution, const std::string& when, DriverActions* out);
  void EndFailed(const std::string& execution, const std::string& reason, DriverActions* out);
  End EndExecution(const std::optional<std::string>& last, DriverActions* out);

  // Checked with the protocol's parser first; false (and a warning) when it fails.
  bool SendChecked(const proto::driver::DriverMessage& message, DriverActions* out);
  void Send(std::string text, DriverActions* out) const;
  static void Emit(DriverActions* out, DriverEventKind kind, std::string message,
                   std::string execution = {}, std::string code = {});
  static void Ignore(const std::string& what, DriverActions* out);
  void RaiseArmStop(DriverActions* out);
  void CloseGracefully(const std::string& why, DriverActions* out);
  void Drop(const std::string& why, DriverActions* out);

  const DriverProtocolSettings settings_;
  Phase phase_ = Phase::kConnecting;
  SessionEnd end_;
  Clock::duration heartbeat_interval_{};
  Clock::time_point next_heartbeat_{};
  bool stop_requested_ = false;
  bool arm_stop_ = false;        // what SetArmStop said last
  bool worker_may_send_ = true;  // false once OnStop has told the daemon the run's end
  std::string dispatched_;       // the dispatch in hand (checked or running), else empty
  std::string running_;          // the accepted one, for the heartbeats
  std::optional<std::string> abort_reason_;
  int invalid_telemetry_ = 0;  // batches of the running execution that failed the checks
};

}  // namespace springtune::drivers::detail
