// The driver's protocol decisions (driver_protocol_state.hpp).
#include "driver_protocol_state.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>
#include <utility>

#include "message_check.hpp"

namespace springtune::drivers::detail {
namespace {

using proto::driver::Abort;
using proto::driver::Accepted;
using proto::driver::DaemonMessage;
using proto::driver::Dispatch;
using proto::driver::Failed;
using proto::driver::Heartbeat;
using proto::driver::Refused;
using proto::driver::Rejected;
using proto::driver::Telemetry;
using proto::driver::Welcome;

// What a daemon hears of an execution the driver program stops.
constexpr const char* kStoppingReason = "the driver is stopping";
// Daemon text quoted in an event, at most.
constexpr std::size_t kQuoteChars = 120;

ProtocolClock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<ProtocolClock::duration>(
      std::chrono::duration<double>(seconds));
}

std::string Quote(const std::string& text) {
  if (text.size() <= kQuoteChars) return "\"" + text + "\"";
  return "\"" + text.substr(0, kQuoteChars) + "...\" (" + std::to_string(text.size()) + " bytes)";
}

// The message of the daemon's error document {"error": {"message"}} in a declined upgrade.
std::string ErrorMessageOf(const std::string& body) {
  const nlohmann::json document = nlohmann::json::parse(body, nullptr, false);
  if (!document.is_object()) return "";
  const auto error = document.find("error");
  if (error == document.end() || !error->is_object()) return "";
  const auto message = error->find("message");
  return message != error->end() && message->is_string() ? message->get<std::string>() : "";
}

// The execution id of a message that claims to be a dispatch, else empty.
std::string DispatchedExecutionOf(const std::string& text) {
  const nlohmann::json document = nlohmann::json::parse(text, nullptr, false);
  if (!document.is_object()) return "";
  const auto type = document.find("type");
  const auto execution = document.find("execution");
  if (type == document.end() || !type->is_string() || *type != "dispatch") return "";
  if (execution == document.end() || !execution->is_string()) return "";
  return execution->get<std::string>();
}

}  // namespace

std::string FormatSeconds(double seconds) {
  std::ostringstream out;
  out.precision(3);
  out << seconds << " s";
  return out.str();
}

DriverProtocolState::DriverProtocolState(DriverProtocolSettings settings)
    : settings_(std::move(settings)) {}

// ---- the connection ----

DriverActions DriverProtocolState::OnStart() {
  DriverActions out;
  Emit(&out, DriverEventKind::kConnecting, "connecting to " + settings_.url);
  return out;
}

DriverActions DriverProtocolState::OnUpgraded(Clock::time_point now) {
  DriverActions out;
  if (phase_ != Phase::kConnecting) return out;
  phase_ = Phase::kAwaitingWelcome;
  Send(settings_.hello_text, &out);
  out.emplace_back(StartTimer{ProtocolTimer::kWelcome, now + Seconds(settings_.welcome_timeout_s)});
  return out;
}

DriverActions DriverProtocolState::OnUpgradeDeclined(unsigned status, const std::string& body) {
  DriverActions out;
  if (phase_ != Phase::kConnecting) return out;
  std::string why = "the daemon declined the WebSocket upgrade: HTTP " + std::to_string(status);
  if (const std::string message = ErrorMessageOf(body); !message.empty()) {
    why += " (" + message + ")";
  }
  if (status == 401 || status == 403) {
    // A token is not fixed by retrying; the operator has to give the right one.
    const bool unauthorized = status == 401;
    end_.fatal = RunResult{
        unauthorized ? kErrorUnauthorized : kErrorForbidden,
        why + (unauthorized ? ": the token is not accepted" : ": the token is not of role driver")};
    Emit(&out, DriverEventKind::kRejected, end_.fatal->message, "", end_.fatal->code);
  }
  Drop(why, &out);
  return out;
}

DriverActions DriverProtocolState::OnText(const std::string& text, Clock::time_point now) {
  DriverActions out;
  // Before the upgrade nothing is read; while closing, what comes is not answered.
  if (phase_ != Phase::kAwaitingWelcome && phase_ != Phase::kWelcomed) return out;
  proto::driver::Parsed<DaemonMessage> parsed = proto::driver::ParseDaemonMessage(text);
  if (!parsed.ok()) {
    OnUnparsable(text, parsed.error, &out);
    return out;
  }
  DaemonMessage& message = *parsed.message;
  if (const auto* welcome = std::get_if<Welcome>(&message)) {
    OnWelcome(*welcome, now, &out);
  } else if (const auto* rejected = std::get_if<Rejected>(&message)) {
    OnRejected(*rejected, &out);
  } else if (auto* dispatch = std::get_if<Dispatch>(&message)) {
    OnDispatch(std::move(*dispatch), &out);
  } else if (const auto* abort = std::get_if<Abort>(&message)) {
    OnAbort(*abort, &out);
  }
  return out;
}

DriverActions DriverProtocolState::OnBinary(std::size_t bytes) {
  DriverActions out;
  if (phase_ != Phase::kAwaitingWelcome && phase_ != Phase::kWelcomed) return out;
  Ignore("a binary frame of " + std::to_string(bytes) + " bytes (the protocol is JSON text)", &out);
  return out;
}

DriverActions DriverProtocolState::OnWelcomeTimer() {
  DriverActions out;
  if (phase_ != Phase::kAwaitingWelcome) return out;
  CloseGracefully("no welcome from the daemon within " +
                      FormatSeconds(settings_.welcome_timeout_s) + " of the hello",
                  &out);
  return out;
}

DriverActions DriverProtocolState::OnHeartbeatTimer(Clock::time_point now) {
  DriverActions out;
  if (phase_ != Phase::kWelcomed) return out;
  Heartbeat heartbeat;
  heartbeat.state = running_.empty() ? "idle" : "running";
  heartbeat.execution = running_;
  const CheckedText checked = SerializeChecked(heartbeat);
  if (checked.text) Send(*checked.text, &out);
  // A fixed rate, not a fixed gap, so the daemon's 3-missed rule sees no drift; after a stall
  // the next one is due an interval from now, not a burst of the missed ones.
  next_heartbeat_ += heartbeat_interval_;
  if (next_heartbeat_ < now) next_heartbeat_ = now + heartbeat_interval_;
  out.emplace_back(StartTimer{ProtocolTimer::kHeartbeat, next_heartbeat_});
  return out;
}

DriverActions DriverProtocolState::OnConnectionLost(const std::string& why) {
  DriverActions out;
  Drop(why, &out);
  return out;
}

void DriverProtocolState::OnUnparsable(const std::string& text,
                                       const std::optional<proto::Error>& error,
                                       DriverActions* out) {
  const std::string what = error ? error->message : std::string("it does not parse");
  // A welcome of another version does not parse (the parser reads `protocol` first); it is
  // the daemon's answer all the same, and not one that retrying changes.
  if (phase_ == Phase::kAwaitingWelcome && error && error->code == kErrorProtocolVersion) {
    out->emplace_back(CancelTimer{ProtocolTimer::kWelcome});
    end_.fatal = RunResult{kErrorProtocolVersion,
                           "the daemon at " + settings_.url + " speaks another protocol: " + what};
    Emit(out, DriverEventKind::kRejected, end_.fatal->message, "", end_.fatal->code);
    return CloseGracefully("protocol version mismatch", out);
  }
  // A dispatch is answered even when it cannot be read, if its execution id can: the daemon
  // would otherwise wait for an accepted or refused that never comes.
  if (phase_ == Phase::kWelcomed) {
    if (const std::string execution = DispatchedExecutionOf(text); !execution.empty()) {
      Refused refused;
      refused.execution = execution;
      refused.code = kRefusedInvalid;
      refused.reason = ClipReason("the dispatch does not pass the protocol's checks: " + what);
      if (SendChecked(refused, out)) {
        Emit(out, DriverEventKind::kDispatchRefused,
             "dispatch " + refused.execution + " refused (invalid): " + what, refused.execution,
             refused.code);
        return;
      }
    }
  }
  Ignore("a daemon message that does not parse (" + what + "): " + Quote(text), out);
}

void DriverProtocolState::OnWelcome(const Welcome& welcome, Clock::time_point now,
                                    DriverActions* out) {
  if (phase_ != Phase::kAwaitingWelcome) return Ignore("a welcome after the welcome", out);
  out->emplace_back(CancelTimer{ProtocolTimer::kWelcome});
  phase_ = Phase::kWelcomed;
  end_.welcomed = true;
  // The parser bounds heartbeat_s; the floor only guards a timer loop against a zero.
  heartbeat_interval_ = Seconds(std::max(welcome.heartbeat_s, 0.01));
  Emit(out, DriverEventKind::kConnected,
       "connected to " + settings_.url + " (heartbeat every " + FormatSeconds(welcome.heartbeat_s) +
           ")");
  next_heartbeat_ = now + heartbeat_interval_;
  out->emplace_back(StartTimer{ProtocolTimer::kHeartbeat, next_heartbeat_});
}

void DriverProtocolState::OnRejected(const Rejected& rejected, DriverActions* out) {
  if (phase_ != Phase::kAwaitingWelcome) return Ignore("a rejection after the welcome", out);
  out->emplace_back(CancelTimer{ProtocolTimer::kWelcome});
  const std::string code = rejected.code.empty() ? kErrorInvalidHello : rejected.code;
  end_.fatal = RunResult{code, "the daemon at " + settings_.url + " rejected the driver (" + code +
                                   "): " + rejected.reason};
  Emit(out, DriverEventKind::kRejected, end_.fatal->message, "", code);
  CloseGracefully("rejected (" + code + ")", out);
}

void DriverProtocolState::OnDispatch(Dispatch dispatch, DriverActions* out) {
  if (phase_ != Phase::kWelcomed) return Ignore("a dispatch before the welcome", out);
  if (!dispatched_.empty()) {
    const Refused refused{dispatch.execution, kRefusedBusy,
                          "the arm is running execution " + dispatched_};
    if (SendChecked(refused, out)) {
      Emit(out, DriverEventKind::kDispatchRefused,
           "dispatch " + dispatch.execution + " refused (busy with " + dispatched_ + ")",
           dispatch.execution, kRefusedBusy);
    }
    return;
  }
  dispatched_ = dispatch.execution;
  abort_reason_.reset();
  invalid_telemetry_ = 0;
  // A fresh execution: the stop of the one before (its abort) is not this one's.
  arm_stop_ = false;
  out->emplace_back(SetArmStop{false});
  out->emplace_back(StartExecution{std::move(dispatch)});
}

void DriverProtocolState::OnAbort(const Abort& abort, DriverActions* out) {
  if (phase_ != Phase::kWelcomed) return Ignore("an abort before the welcome", out);
  if (dispatched_.empty() || dispatched_ != abort.execution) {
    return Ignore("an abort of execution " + abort.execution + ", not running here", out);
  }
  abort_reason_ = abort.reason;
  RaiseArmStop(out);
}

// ---- the program ----

DriverActions DriverProtocolState::OnStop() {
  DriverActions out;
  stop_requested_ = true;
  if (phase_ == Phase::kDone) return out;
  RaiseArmStop(&out);
  if (phase_ == Phase::kConnecting) {
    Drop("stopped", &out);
    return out;
  }
  // Once: a second Stop() (a second signal) must not tell the daemon twice.
  if (!running_.empty() && worker_may_send_) {
    const CheckedText failed = SerializeChecked(Failed{running_, kStoppingReason});
    if (failed.text) Send(*failed.text, &out);
    Emit(&out, DriverEventKind::kExecutionFailed,
         "execution " + running_ + " failed: " + kStoppingReason, running_);
  }
  // Whatever the arm returns now is not news: the daemon has just been told.
  worker_may_send_ = false;
  CloseGracefully("stopped", &out);
  return out;
}

// ---- the execution ----

DriverActions DriverProtocolState::OnExecutionNotStarted(const std::string& execution,
                                                         const std::string& what) {
  DriverActions out;
  if (dispatched_ == execution) dispatched_.clear();
  SendChecked(Refused{execution, kRefusedInvalid,
                      ClipReason("the driver cannot start an execution: " + what)},
              &out);
  return out;
}

DriverActions DriverProtocolState::OnCheckDone(const Dispatch& dispatch, CheckOutcome check) {
  DriverActions out;
  const std::string& execution = dispatch.execution;
  if (check.accepted && check.stiffness_mismatch.empty()) {
    check.stiffness_mismatch.assign(dispatch.theta.size(), 0.0);
  }
  if (!check.accepted) {
    Refused refused{execution, check.code, ClipReason(check.reason)};
    CheckedText text = SerializeChecked(refused);
    if (!text.text) {
      // An arm's own refusal code outside the protocol's: still refused, as "invalid".
      refused = Refused{execution, kRefusedInvalid, ClipReason(check.code + ": " + check.reason)};
      text = SerializeChecked(refused);
    }
    EndExecution(text.text, &out);
    Emit(&out, DriverEventKind::kDispatchRefused,
         "dispatch " + execution + " refused (" + refused.code + "): " + refused.reason, execution,
         refused.code);
    return out;
  }
  if (arm_stop_) {
    EndAfterStop(execution, "before it started", &out);
    return out;
  }
  const CheckedText accepted = SerializeChecked(Accepted{execution, check.stiffness_mismatch});
  if (!accepted.text) {
    const Refused refused{execution, kRefusedInvalid,
                          ClipReason("the arm accepted with an invalid answer: " + accepted.error)};
    EndExecution(SerializeChecked(refused).text, &out);
    Emit(&out, DriverEventKind::kDispatchRefused,
         "dispatch " + execution + " refused (invalid): " + refused.reason, execution,
         refused.code);
    return out;
  }
  running_ = execution;
  Send(*accepted.text, &out);
  Emit(&out, DriverEventKind::kDispatchAccepted,
       "dispatch " + execution + " accepted (job " + dispatch.job + ", " +
           std::to_string(dispatch.cycles) + " cycles)",
       execution);
  out.emplace_back(RunArm{});
  return out;
}

DriverActions DriverProtocolState::OnTelemetry(const std::string& execution, Telemetry batch) {
  DriverActions out;
  batch.execution = execution;
  CheckedText checked = SerializeChecked(batch);
  if (!checked.text) {
    if (invalid_telemetry_++ == 0) {
      Emit(&out, DriverEventKind::kWarning,
           "a telemetry batch of execution " + execution +
               " fails the protocol's checks and is not sent: " + checked.error,
           execution);
    }
    return out;
  }
  if (!Open() || !worker_may_send_) return out;
  out.emplace_back(SendText{std::move(*checked.text), true});
  return out;
}

DriverActions DriverProtocolState::OnRunDone(const std::string& execution, ExecutionReport result) {
  DriverActions out;
  if (invalid_telemetry_ > 1) {
    Emit(&out, DriverEventKind::kWarning,
         std::to_string(invalid_telemetry_) + " telemetry batches of execution " + execution +
             " failed the protocol's checks and were not sent",
         execution);
  }
  if (arm_stop_) {
    EndAfterStop(execution, "mid-run", &out);
    return out;
  }
  if (!result.completed) {
    EndFailed(execution, result.failure.empty() ? "the arm gave no reason" : result.failure, &out);
    return out;
  }
  result.report.execution = execution;
  if (result.report.measured.is_null()) {
    result.report.measured = {{"J1", nullptr}, {"J2", nullptr}, {"JT", nullptr}};
  }
  const CheckedText report = SerializeChecked(result.report);
  if (!report.text) {
    EndFailed(execution, "the arm's report is invalid: " + report.error, &out);
    return out;
  }
  if (EndExecution(report.text, &out) == End::kSent) {
    Emit(&out, DriverEventKind::kExecutionFinished,
         "execution " + execution + " finished: " + std::to_string(result.report.cycles) +
             " cycles, report sent",
         execution);
  }
  return out;
}

// The arm was stopped. By the daemon's abort: nothing more is sent for the execution
// (proto/DRIVERS.md: the daemon has written it off; a report would contradict it). By
// Stop(): `failed`, sent from here or from OnStop(), whichever comes first (the other is
// suppressed). By a dropped connection: nothing can be sent.
void DriverProtocolState::EndAfterStop(const std::string& execution, const std::string& when,
                                       DriverActions* out) {
  const std::optional<std::string> aborted = abort_reason_;
  if (!aborted && stop_requested_) return EndFailed(execution, kStoppingReason, out);
  EndExecution(std::nullopt, out);
  Emit(out, DriverEventKind::kExecutionStopped,
       "execution " + execution + " stopped " + when +
           (aborted ? ": aborted by the daemon (" + *aborted + ")" : ": the connection is gone"),
       execution);
}

void DriverProtocolState::EndFailed(const std::string& execution, const std::string& reason,
                                    DriverActions* out) {
  const End end = EndExecution(SerializeChecked(Failed{execution, ClipReason(reason)}).text, out);
  if (end == End::kSent) {
    Emit(out, DriverEventKind::kExecutionFailed, "execution " + execution + " failed: " + reason,
         execution);
  } else if (end == End::kClosed) {
    Emit(out, DriverEventKind::kExecutionStopped,
         "execution " + execution + " ended (" + reason + "), but the connection is gone",
         execution);
  }
}

// The last message of an execution and the end of it, together: a heartbeat is either
// before both or after both. kSuppressed: OnStop() has told the daemon already.
DriverProtocolState::End DriverProtocolState::EndExecution(const std::optional<std::string>& last,
                                                           DriverActions* out) {
  running_.clear();
  dispatched_.clear();
  if (!Open()) return End::kClosed;
  if (!worker_may_send_) return End::kSuppressed;
  if (last) Send(*last, out);
  return End::kSent;
}

// ---- helpers ----

bool DriverProtocolState::SendChecked(const proto::driver::DriverMessage& message,
                                      DriverActions* out) {
  const CheckedText checked = SerializeChecked(message);
  if (!checked.text) {
    Emit(out, DriverEventKind::kWarning,
         std::string("not sent: a ") + proto::driver::TypeOf(message) +
             " that fails the protocol's checks: " + checked.error);
    return false;
  }
  Send(*checked.text, out);
  return true;
}

void DriverProtocolState::Send(std::string text, DriverActions* out) const {
  if (Open()) out->emplace_back(SendText{std::move(text), false});
}

void DriverProtocolState::Emit(DriverActions* out, DriverEventKind kind, std::string message,
                               std::string execution, std::string code) {
  DriverEvent event;
  event.kind = kind;
  event.message = std::move(message);
  event.execution = std::move(execution);
  event.code = std::move(code);
  out->emplace_back(EmitEvent{std::move(event)});
}

void DriverProtocolState::Ignore(const std::string& what, DriverActions* out) {
  Emit(out, DriverEventKind::kIgnoredMessage, "ignored " + what);
}

void DriverProtocolState::RaiseArmStop(DriverActions* out) {
  arm_stop_ = true;
  out->emplace_back(SetArmStop{true});
}

// Write what is queued, then a normal close; the session feeds OnConnectionLost when the
// daemon answers it or after a grace period.
void DriverProtocolState::CloseGracefully(const std::string& why, DriverActions* out) {
  if (phase_ == Phase::kClosing || phase_ == Phase::kDone) return;
  if (end_.why.empty()) end_.why = why;
  phase_ = Phase::kClosing;
  RaiseArmStop(out);
  out->emplace_back(CancelTimer{ProtocolTimer::kHeartbeat});
  out->emplace_back(CancelTimer{ProtocolTimer::kWelcome});
  out->emplace_back(CloseConnection{end_.why});
}

// The daemon marks an execution whose connection dropped as aborted, so the arm must not go
// on moving.
void DriverProtocolState::Drop(const std::string& why, DriverActions* out) {
  if (phase_ == Phase::kDone) return;
  phase_ = Phase::kDone;
  if (end_.why.empty()) end_.why = why;
  RaiseArmStop(out);
  out->emplace_back(DropConnection{end_.why});
}

}  // namespace springtune::drivers::detail
