// One driver connection over Beast (driver_session.hpp). All protocol state lives on the
// connection's thread (the one running the io_context, inside Run); the execution thread
// touches only what is under `mutex_`: the outbox and which execution is in hand. That is what
// lets a heartbeat never say "running" before its `accepted` is queued, nor after its report.
//
// Writes go through one queue because a WebSocket stream takes one write at a time; the
// execution thread queues and posts a flush, the connection's thread writes. Everything that
// ends the connection funnels into Finish(), which is idempotent and stops the arm: the daemon
// marks an execution whose connection dropped as aborted, so the arm must not go on moving.
#include "driver_session.hpp"

#include <algorithm>
#include <atomic>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstddef>
#include <deque>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <system_error>
#include <thread>
#include <utility>
#include <variant>

#include "message_check.hpp"

namespace springtune::drivers::detail {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

using proto::driver::Abort;
using proto::driver::Accepted;
using proto::driver::DaemonMessage;
using proto::driver::Dispatch;
using proto::driver::DriverMessage;
using proto::driver::Failed;
using proto::driver::Heartbeat;
using proto::driver::Refused;
using proto::driver::Rejected;
using proto::driver::Telemetry;
using proto::driver::Welcome;

using Clock = std::chrono::steady_clock;

// A graceful close that the daemon does not answer in this time is cut.
constexpr std::chrono::seconds kCloseGrace{2};
// What a daemon hears of an execution the driver program stops.
constexpr const char* kStoppingReason = "the driver is stopping";
// Daemon text quoted in an event, at most.
constexpr std::size_t kQuoteChars = 120;

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

std::string FormatSeconds(double seconds) {
  std::ostringstream out;
  out.precision(3);
  out << seconds << " s";
  return out.str();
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

class BeastSession;

// The sink handed to Arm::Run: names the execution and queues through the session.
class ExecutionSink final : public TelemetrySink {
 public:
  ExecutionSink(BeastSession& session, std::string execution)
      : session_(session), execution_(std::move(execution)) {}
  bool Push(Telemetry batch) override;

  int invalid = 0;  // batches that failed the protocol's checks

 private:
  BeastSession& session_;
  std::string execution_;
};

class BeastSession final : public DriverSession {
 public:
  BeastSession(const DriverOptions& options, ServerUrl url, std::string hello_text, Arm& arm,
               EventLog& log)
      : options_(options),
        url_(std::move(url)),
        hello_text_(std::move(hello_text)),
        arm_(arm),
        log_(log) {}

  ~BeastSession() override {
    arm_stop_ = true;
    JoinWorker();
  }

  SessionEnd Run() override {
    try {
      Start();
      ioc_.run();
    } catch (const std::exception& e) {
      CloseAfterException(e.what());
    } catch (...) {
      CloseAfterException("an unknown exception");
    }
    arm_stop_ = true;
    if (worker_active_) {
      log_.Emit(DriverEventKind::kWarning, "waiting for the arm to stop its execution");
    }
    JoinWorker();
    return end_;
  }

  void Stop() override {
    stop_requested_ = true;
    arm_stop_ = true;
    net::post(ioc_, [this] { OnStop(); });
  }

  // The execution thread's way out (ExecutionSink::Push).
  bool QueueTelemetry(std::string text) {
    bool first_drop = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!open_ || !worker_may_send_) return false;
      if (queued_telemetry_bytes_ + text.size() <= options_.max_queued_telemetry_bytes) {
        queued_telemetry_bytes_ += text.size();
        outbox_.push_back({std::move(text), true});
        PostFlushLocked();
        return true;
      }
      first_drop = dropped_telemetry_++ == 0;
    }
    if (first_drop) {
      log_.Emit(DriverEventKind::kWarning,
                "telemetry comes faster than the connection sends it: batches beyond " +
                    std::to_string(options_.max_queued_telemetry_bytes) +
                    " bytes queued are dropped");
    }
    return false;
  }

  EventLog& log() { return log_; }

 private:
  enum class Phase {
    kResolving,
    kConnecting,
    kUpgrading,
    kAwaitingWelcome,
    kWelcomed,
    kClosing,
    kDone
  };

  struct Frame {
    std::string text;
    bool telemetry = false;
  };

  // ---- connecting (the connection's thread) ----

  void Start() {
    log_.Emit(DriverEventKind::kConnecting, "connecting to " + url_.WebSocketUrl());
    phase_ = Phase::kResolving;
    resolver_.async_resolve(
        url_.host, std::to_string(url_.port),
        [this](beast::error_code ec, const tcp::resolver::results_type& to) { OnResolve(ec, to); });
  }

  void OnResolve(beast::error_code ec, const tcp::resolver::results_type& endpoints) {
    if (phase_ == Phase::kDone) return;
    if (ec) return Finish("cannot resolve " + url_.host + ": " + ec.message());
    phase_ = Phase::kConnecting;
    beast::tcp_stream& stream = beast::get_lowest_layer(ws_);
    stream.expires_after(Seconds(options_.connect_timeout_s));
    stream.async_connect(endpoints, [this](beast::error_code connect_ec, const tcp::endpoint&) {
      OnConnect(connect_ec);
    });
  }

  void OnConnect(beast::error_code ec) {
    if (phase_ == Phase::kDone) return;
    if (ec) {
      return Finish("cannot connect to " + url_.Authority() + ": " +
                    (ec == beast::error::timeout
                         ? "no answer within " + FormatSeconds(options_.connect_timeout_s)
                         : ec.message()));
    }
    // From here the WebSocket's own timers apply (tcp_stream's would cut an idle connection).
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = Seconds(options_.connect_timeout_s);
    timeout.idle_timeout = Seconds(options_.silence_timeout_s);
    timeout.keep_alive_pings = true;
    ws_.set_option(timeout);
    ws_.set_option(websocket::stream_base::decorator(
        [token = options_.token](websocket::request_type& request) {
          if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
          request.set(http::field::user_agent, "springtune-driver-sdk");
        }));
    ws_.read_message_max(options_.max_message_bytes);
    phase_ = Phase::kUpgrading;
    ws_.async_handshake(upgrade_response_, url_.Authority(), kConnectPath,
                        [this](beast::error_code handshake_ec) { OnHandshake(handshake_ec); });
  }

  void OnHandshake(beast::error_code ec) {
    if (phase_ == Phase::kDone) return;
    if (ec == websocket::error::upgrade_declined) return OnUpgradeDeclined();
    if (ec)
      return Finish("the WebSocket upgrade at " + url_.WebSocketUrl() + " failed: " + ec.message());
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      open_ = true;
    }
    phase_ = Phase::kAwaitingWelcome;
    QueueFromHere(hello_text_);
    welcome_timer_.expires_after(Seconds(options_.welcome_timeout_s));
    welcome_timer_.async_wait([this](beast::error_code timer_ec) {
      if (timer_ec || phase_ != Phase::kAwaitingWelcome) return;
      CloseGracefully("no welcome from the daemon within " +
                      FormatSeconds(options_.welcome_timeout_s) + " of the hello");
    });
    Read();
  }

  void OnUpgradeDeclined() {
    const unsigned status = upgrade_response_.result_int();
    std::string why = "the daemon declined the WebSocket upgrade: HTTP " + std::to_string(status);
    if (const std::string message = ErrorMessageOf(upgrade_response_.body()); !message.empty()) {
      why += " (" + message + ")";
    }
    if (status == 401 || status == 403) {
      // A token is not fixed by retrying; the operator has to give the right one.
      const bool unauthorized = status == 401;
      end_.fatal = RunResult{unauthorized ? kErrorUnauthorized : kErrorForbidden,
                             why + (unauthorized ? ": the token is not accepted"
                                                 : ": the token is not of role driver")};
      log_.Emit(DriverEventKind::kRejected, end_.fatal->message, "", end_.fatal->code);
    }
    Finish(why);
  }

  // ---- reading (the connection's thread) ----

  void Read() {
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t /*bytes*/) { OnRead(ec); });
  }

  void OnRead(beast::error_code ec) {
    if (phase_ == Phase::kDone) return;
    if (ec) {
      if (ec == websocket::error::closed) {
        const std::string reason(ws_.reason().reason.c_str());
        return Finish("the daemon closed the connection" +
                      (reason.empty() ? std::string() : " (" + reason + ")"));
      }
      if (ec == beast::error::timeout) {
        return Finish("nothing heard from the daemon for " +
                      FormatSeconds(options_.silence_timeout_s));
      }
      return Finish("the connection broke: " + ec.message());
    }
    const bool text = ws_.got_text();
    std::string frame = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (phase_ != Phase::kClosing) {
      if (text) {
        Handle(frame);
      } else {
        Ignore("a binary frame of " + std::to_string(frame.size()) +
               " bytes (the protocol is JSON text)");
      }
    }
    if (phase_ != Phase::kDone) Read();
  }

  void Handle(const std::string& text) {
    proto::driver::Parsed<DaemonMessage> parsed = proto::driver::ParseDaemonMessage(text);
    if (!parsed.ok()) return OnUnparsable(text, parsed.error);
    DaemonMessage& message = *parsed.message;
    if (const auto* welcome = std::get_if<Welcome>(&message)) return OnWelcome(*welcome);
    if (const auto* rejected = std::get_if<Rejected>(&message)) return OnRejected(*rejected);
    if (auto* dispatch = std::get_if<Dispatch>(&message)) return OnDispatch(std::move(*dispatch));
    if (const auto* abort = std::get_if<Abort>(&message)) return OnAbort(*abort);
  }

  void OnUnparsable(const std::string& text, const std::optional<proto::Error>& error) {
    const std::string what = error ? error->message : std::string("it does not parse");
    // A welcome of another version does not parse (the parser reads `protocol` first); it is
    // the daemon's answer all the same, and not one that retrying changes.
    if (phase_ == Phase::kAwaitingWelcome && error && error->code == kErrorProtocolVersion) {
      welcome_timer_.cancel();
      end_.fatal = RunResult{kErrorProtocolVersion, "the daemon at " + url_.WebSocketUrl() +
                                                        " speaks another protocol: " + what};
      log_.Emit(DriverEventKind::kRejected, end_.fatal->message, "", end_.fatal->code);
      return CloseGracefully("protocol version mismatch");
    }
    // A dispatch is answered even when it cannot be read, if its execution id can: the daemon
    // would otherwise wait for an accepted or refused that never comes.
    const nlohmann::json document = nlohmann::json::parse(text, nullptr, false);
    if (phase_ == Phase::kWelcomed && document.is_object()) {
      const auto type = document.find("type");
      const auto execution = document.find("execution");
      if (type != document.end() && type->is_string() && *type == "dispatch" &&
          execution != document.end() && execution->is_string()) {
        Refused refused;
        refused.execution = execution->get<std::string>();
        refused.code = kRefusedInvalid;
        refused.reason = ClipReason("the dispatch does not pass the protocol's checks: " + what);
        if (QueueFromHere(refused)) {
          log_.Emit(DriverEventKind::kDispatchRefused,
                    "dispatch " + refused.execution + " refused (invalid): " + what,
                    refused.execution, refused.code);
          return;
        }
      }
    }
    Ignore("a daemon message that does not parse (" + what + "): " + Quote(text));
  }

  void OnWelcome(const Welcome& welcome) {
    if (phase_ != Phase::kAwaitingWelcome) return Ignore("a welcome after the welcome");
    welcome_timer_.cancel();
    phase_ = Phase::kWelcomed;
    end_.welcomed = true;
    // The parser bounds heartbeat_s; the floor only guards a timer loop against a zero.
    heartbeat_interval_ = Seconds(std::max(welcome.heartbeat_s, 0.01));
    log_.Emit(DriverEventKind::kConnected, "connected to " + url_.WebSocketUrl() +
                                               " (heartbeat every " +
                                               FormatSeconds(welcome.heartbeat_s) + ")");
    next_heartbeat_ = Clock::now() + heartbeat_interval_;
    ScheduleHeartbeat();
  }

  void OnRejected(const Rejected& rejected) {
    if (phase_ != Phase::kAwaitingWelcome) return Ignore("a rejection after the welcome");
    welcome_timer_.cancel();
    const std::string code = rejected.code.empty() ? kErrorInvalidHello : rejected.code;
    end_.fatal = RunResult{code, "the daemon at " + url_.WebSocketUrl() + " rejected the driver (" +
                                     code + "): " + rejected.reason};
    log_.Emit(DriverEventKind::kRejected, end_.fatal->message, "", code);
    CloseGracefully("rejected (" + code + ")");
  }

  void OnDispatch(Dispatch dispatch) {
    if (phase_ != Phase::kWelcomed) return Ignore("a dispatch before the welcome");
    std::string busy_with;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!dispatched_.empty()) {
        busy_with = dispatched_;
      } else {
        dispatched_ = dispatch.execution;
        abort_reason_.reset();
      }
    }
    if (!busy_with.empty()) {
      Refused refused{dispatch.execution, kRefusedBusy,
                      "the arm is running execution " + busy_with};
      if (QueueFromHere(refused)) {
        log_.Emit(DriverEventKind::kDispatchRefused,
                  "dispatch " + dispatch.execution + " refused (busy with " + busy_with + ")",
                  dispatch.execution, kRefusedBusy);
      }
      return;
    }
    // The previous execution's thread has returned (it cleared dispatched_ last of all).
    JoinWorker();
    arm_stop_ = stop_requested_.load();
    worker_active_ = true;
    try {
      worker_ = std::thread([this, dispatch = std::move(dispatch)] {
        Execute(dispatch);
        worker_active_ = false;
      });
    } catch (const std::system_error& e) {
      worker_active_ = false;
      std::string execution;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        execution = std::exchange(dispatched_, std::string());
      }
      QueueFromHere(Refused{execution, kRefusedInvalid,
                            std::string("the driver cannot start an execution: ") + e.what()});
    }
  }

  void OnAbort(const Abort& abort) {
    if (phase_ != Phase::kWelcomed) return Ignore("an abort before the welcome");
    bool ours = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ours = !dispatched_.empty() && dispatched_ == abort.execution;
      if (ours) abort_reason_ = abort.reason;
    }
    if (!ours) return Ignore("an abort of execution " + abort.execution + ", not running here");
    arm_stop_ = true;
  }

  void Ignore(const std::string& what) {
    log_.Emit(DriverEventKind::kIgnoredMessage, "ignored " + what);
  }

  // ---- heartbeats (the connection's thread) ----

  void ScheduleHeartbeat() {
    heartbeat_timer_.expires_at(next_heartbeat_);
    heartbeat_timer_.async_wait([this](beast::error_code ec) {
      if (ec || phase_ != Phase::kWelcomed) return;
      SendHeartbeat();
      // A fixed rate, not a fixed gap, so the daemon's 3-missed rule sees no drift; after a
      // stall the next one is due an interval from now, not a burst of the missed ones.
      next_heartbeat_ += heartbeat_interval_;
      if (next_heartbeat_ < Clock::now()) next_heartbeat_ = Clock::now() + heartbeat_interval_;
      ScheduleHeartbeat();
    });
  }

  void SendHeartbeat() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      Heartbeat heartbeat;
      heartbeat.state = running_.empty() ? "idle" : "running";
      heartbeat.execution = running_;
      const CheckedText checked = SerializeChecked(heartbeat);
      if (checked.text) QueueLocked(*checked.text);
    }
    Flush();
  }

  // ---- the execution thread ----

  void Execute(const Dispatch& dispatch) {
    const std::string& execution = dispatch.execution;
    CheckOutcome check;
    try {
      check = arm_.CheckDispatch(dispatch);
    } catch (const std::exception& e) {
      check =
          CheckOutcome::Refuse(kRefusedInvalid, std::string("the arm's check threw: ") + e.what());
    } catch (...) {
      check = CheckOutcome::Refuse(kRefusedInvalid, "the arm's check threw");
    }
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
      EndExecution(text.text);
      log_.Emit(DriverEventKind::kDispatchRefused,
                "dispatch " + execution + " refused (" + refused.code + "): " + refused.reason,
                execution, refused.code);
      return;
    }
    if (arm_stop_) return EndAfterStop(execution, "before it started");

    const CheckedText accepted = SerializeChecked(Accepted{execution, check.stiffness_mismatch});
    if (!accepted.text) {
      Refused refused{execution, kRefusedInvalid,
                      ClipReason("the arm accepted with an invalid answer: " + accepted.error)};
      EndExecution(SerializeChecked(refused).text);
      log_.Emit(DriverEventKind::kDispatchRefused,
                "dispatch " + execution + " refused (invalid): " + refused.reason, execution,
                refused.code);
      return;
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      running_ = execution;
      QueueLocked(*accepted.text);
      PostFlushLocked();
    }
    log_.Emit(DriverEventKind::kDispatchAccepted,
              "dispatch " + execution + " accepted (job " + dispatch.job + ", " +
                  std::to_string(dispatch.cycles) + " cycles)",
              execution);

    ExecutionSink sink(*this, execution);
    ExecutionReport result;
    try {
      result = arm_.Run(dispatch, sink, arm_stop_);
    } catch (const std::exception& e) {
      result = ExecutionReport::Failed(std::string("the arm's run threw: ") + e.what());
    } catch (...) {
      result = ExecutionReport::Failed("the arm's run threw");
    }
    if (sink.invalid > 1) {
      log_.Emit(DriverEventKind::kWarning,
                std::to_string(sink.invalid) + " telemetry batches of execution " + execution +
                    " failed the protocol's checks and were not sent",
                execution);
    }

    if (arm_stop_) return EndAfterStop(execution, "mid-run");
    if (!result.completed) {
      return EndFailed(execution,
                       result.failure.empty() ? "the arm gave no reason" : result.failure);
    }
    result.report.execution = execution;
    if (result.report.measured.is_null()) {
      result.report.measured = {{"J1", nullptr}, {"J2", nullptr}, {"JT", nullptr}};
    }
    const CheckedText report = SerializeChecked(result.report);
    if (!report.text) return EndFailed(execution, "the arm's report is invalid: " + report.error);
    if (EndExecution(report.text) == End::kSent) {
      log_.Emit(DriverEventKind::kExecutionFinished,
                "execution " + execution + " finished: " + std::to_string(result.report.cycles) +
                    " cycles, report sent",
                execution);
    }
  }

  // The arm was stopped. By the daemon's abort: nothing more is sent for the execution
  // (proto/DRIVERS.md: the daemon has written it off; a report would contradict it). By
  // Stop(): `failed`, sent from here or from OnStop(), whichever comes first (the other is
  // suppressed). By a dropped connection: nothing can be sent.
  void EndAfterStop(const std::string& execution, const std::string& when) {
    std::optional<std::string> aborted;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      aborted = abort_reason_;
    }
    if (!aborted && stop_requested_) return EndFailed(execution, kStoppingReason);
    EndExecution(std::nullopt);
    log_.Emit(
        DriverEventKind::kExecutionStopped,
        "execution " + execution + " stopped " + when +
            (aborted ? ": aborted by the daemon (" + *aborted + ")" : ": the connection is gone"),
        execution);
  }

  void EndFailed(const std::string& execution, const std::string& reason) {
    const End end = EndExecution(SerializeChecked(Failed{execution, ClipReason(reason)}).text);
    if (end == End::kSent) {
      log_.Emit(DriverEventKind::kExecutionFailed, "execution " + execution + " failed: " + reason,
                execution);
    } else if (end == End::kClosed) {
      log_.Emit(DriverEventKind::kExecutionStopped,
                "execution " + execution + " ended (" + reason + "), but the connection is gone",
                execution);
    }
  }

  enum class End { kSent, kSuppressed, kClosed };

  // The last message of an execution and the end of it, together: a heartbeat is either
  // before both or after both. kSuppressed: OnStop() has told the daemon already.
  End EndExecution(const std::optional<std::string>& last) {
    const std::lock_guard<std::mutex> lock(mutex_);
    running_.clear();
    dispatched_.clear();
    if (!open_) return End::kClosed;
    if (!worker_may_send_) return End::kSuppressed;
    if (last) {
      QueueLocked(*last);
      PostFlushLocked();
    }
    return End::kSent;
  }

  void JoinWorker() {
    if (worker_.joinable()) worker_.join();
  }

  // ---- writing ----

  // Under mutex_. Only while the connection is open.
  void QueueLocked(std::string text) {
    if (open_) outbox_.push_back({std::move(text), false});
  }

  // Under mutex_, from the execution thread: have the connection's thread write.
  void PostFlushLocked() {
    if (!open_ || flush_posted_) return;
    flush_posted_ = true;
    net::post(ioc_, [this] { Flush(); });
  }

  // The connection's thread: queue and write. False when the message fails its check.
  bool QueueFromHere(const DriverMessage& message) {
    const CheckedText checked = SerializeChecked(message);
    if (!checked.text) {
      log_.Emit(DriverEventKind::kWarning,
                std::string("not sent: a ") + proto::driver::TypeOf(message) +
                    " that fails the protocol's checks: " + checked.error);
      return false;
    }
    QueueFromHere(*checked.text);
    return true;
  }

  void QueueFromHere(std::string text) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      QueueLocked(std::move(text));
    }
    Flush();
  }

  void Flush() {
    if (writing_ || phase_ == Phase::kDone) return;
    Frame frame;
    bool drained = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      flush_posted_ = false;
      if (outbox_.empty()) {
        drained = true;
      } else {
        frame = std::move(outbox_.front());
        outbox_.pop_front();
        if (frame.telemetry) queued_telemetry_bytes_ -= frame.text.size();
      }
    }
    if (drained) {
      if (phase_ == Phase::kClosing && !close_started_) StartClose();
      return;
    }
    in_flight_ = std::move(frame.text);
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(in_flight_), [this](beast::error_code ec, std::size_t) {
      writing_ = false;
      if (phase_ == Phase::kDone) return;
      if (ec) return Finish("the connection broke while writing: " + ec.message());
      Flush();
    });
  }

  // ---- ending ----

  void OnStop() {
    if (phase_ == Phase::kDone) return;
    arm_stop_ = true;
    if (phase_ == Phase::kResolving || phase_ == Phase::kConnecting ||
        phase_ == Phase::kUpgrading) {
      return Finish("stopped");
    }
    std::string running;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      running = running_;
      if (!running.empty()) {
        const CheckedText failed = SerializeChecked(Failed{running, kStoppingReason});
        if (failed.text) QueueLocked(*failed.text);
      }
      // Whatever the arm returns now is not news: the daemon has just been told.
      worker_may_send_ = false;
    }
    if (!running.empty()) {
      log_.Emit(DriverEventKind::kExecutionFailed,
                "execution " + running + " failed: " + kStoppingReason, running);
    }
    CloseGracefully("stopped");
  }

  // Write what is queued, then a normal close; Finish when the daemon answers it or after a
  // grace period.
  void CloseGracefully(const std::string& why) {
    if (phase_ == Phase::kClosing || phase_ == Phase::kDone) return;
    if (end_.why.empty()) end_.why = why;
    phase_ = Phase::kClosing;
    arm_stop_ = true;
    heartbeat_timer_.cancel();
    welcome_timer_.cancel();
    close_timer_.expires_after(kCloseGrace);
    close_timer_.async_wait([this](beast::error_code ec) {
      if (!ec) Finish(end_.why);
    });
    Flush();
  }

  void StartClose() {
    close_started_ = true;
    ws_.async_close(websocket::close_code::normal,
                    [this](beast::error_code /*ec*/) { Finish(end_.why); });
  }

  void Finish(const std::string& why) {
    if (phase_ == Phase::kDone) return;
    phase_ = Phase::kDone;
    if (end_.why.empty()) end_.why = why;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      open_ = false;
      outbox_.clear();
      queued_telemetry_bytes_ = 0;
    }
    arm_stop_ = true;
    resolver_.cancel();
    heartbeat_timer_.cancel();
    welcome_timer_.cancel();
    close_timer_.cancel();
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).socket().close(ignored);
    // Beast's WebSocket keeps its own timeout timer (handshake, idle) pending after the socket
    // is gone, which would hold run() up to silence_timeout_s: nothing left here is worth
    // waiting for, so the loop ends now and the pending handlers die with the io_context.
    ioc_.stop();
  }

  void CloseAfterException(const std::string& what) {
    if (end_.why.empty()) end_.why = "internal error of the driver SDK: " + what;
    try {
      Finish(end_.why);
    } catch (...) {  // NOLINT(bugprone-empty-catch): the socket is dropped with the session
    }
  }

  const DriverOptions& options_;
  const ServerUrl url_;
  const std::string hello_text_;
  Arm& arm_;
  EventLog& log_;

  // The connection's thread only.
  net::io_context ioc_{1};
  tcp::resolver resolver_{ioc_};
  websocket::stream<beast::tcp_stream> ws_{ioc_};
  websocket::response_type upgrade_response_;
  beast::flat_buffer buffer_;
  net::steady_timer welcome_timer_{ioc_};
  net::steady_timer heartbeat_timer_{ioc_};
  net::steady_timer close_timer_{ioc_};
  Clock::duration heartbeat_interval_{};
  Clock::time_point next_heartbeat_{};
  Phase phase_ = Phase::kResolving;
  bool writing_ = false;
  bool close_started_ = false;
  std::string in_flight_;  // the frame being written: its buffer must outlive the write
  SessionEnd end_;

  // Shared with the execution thread, under mutex_.
  std::mutex mutex_;
  std::deque<Frame> outbox_;
  std::size_t queued_telemetry_bytes_ = 0;
  int dropped_telemetry_ = 0;
  bool open_ = false;            // the WebSocket is up: frames may be queued
  bool worker_may_send_ = true;  // false once Stop() has told the daemon the run's end
  bool flush_posted_ = false;
  std::string dispatched_;  // the dispatch in hand (checked or running), else empty
  std::string running_;     // the accepted one, for the heartbeats
  std::optional<std::string> abort_reason_;

  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> arm_stop_{false};  // Arm::Run's `stop`
  std::atomic<bool> worker_active_{false};
  std::thread worker_;
};

bool ExecutionSink::Push(Telemetry batch) {
  batch.execution = execution_;
  CheckedText checked = SerializeChecked(batch);
  if (!checked.text) {
    if (invalid++ == 0) {
      session_.log().Emit(DriverEventKind::kWarning,
                          "a telemetry batch of execution " + execution_ +
                              " fails the protocol's checks and is not sent: " + checked.error,
                          execution_);
    }
    return false;
  }
  return session_.QueueTelemetry(std::move(*checked.text));
}

}  // namespace

std::shared_ptr<DriverSession> DriverSession::Create(const DriverOptions& options, ServerUrl url,
                                                     std::string hello_text, Arm& arm,
                                                     EventLog& log) {
  return std::make_shared<BeastSession>(options, std::move(url), std::move(hello_text), arm, log);
}

}  // namespace springtune::drivers::detail
