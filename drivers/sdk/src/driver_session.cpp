// One driver connection over Beast (driver_session.hpp): the bytes, the timers and the
// execution thread. What is sent and when, and what an execution's end says, is decided by
// DriverProtocolState; this file feeds it what happens and carries out what it answers.
//
// The protocol and the outbox change under one lock (`mutex_`), fed from the connection's
// thread (the one running the io_context, inside Run), the execution thread and Stop(): a
// frame the protocol answers is queued before anyone else can feed it, so a heartbeat never
// says "running" before its `accepted` is queued, nor after its report. Writes go through one
// queue because a WebSocket stream takes one write at a time; only the connection's thread
// writes, and what the protocol asks of the connection (timers, close, drop, a new execution)
// runs there too. Everything that ends the connection funnels into Finish(), which is
// idempotent; the protocol raises the arm's `stop` before it.
#include "driver_session.hpp"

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
#include <functional>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>
#include <variant>

namespace springtune::drivers::detail {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

using proto::driver::Dispatch;
using proto::driver::Telemetry;

using Clock = ProtocolClock;

// A graceful close that the daemon does not answer in this time is cut.
constexpr std::chrono::seconds kCloseGrace{2};

Clock::duration Seconds(double seconds) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

class BeastSession;

// The sink handed to Arm::Run: names the execution and feeds the protocol through the session.
class ExecutionSink final : public TelemetrySink {
 public:
  ExecutionSink(BeastSession& session, std::string execution)
      : session_(session), execution_(std::move(execution)) {}
  bool Push(Telemetry batch) override;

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
        arm_(arm),
        log_(log),
        protocol_(DriverProtocolSettings{url_.WebSocketUrl(), std::move(hello_text),
                                         options.welcome_timeout_s}) {}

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
    const std::lock_guard<std::mutex> lock(mutex_);
    return protocol_.end();
  }

  void Stop() override {
    // The protocol raises the arm's stop under the lock, so that an execution ending on it is
    // seen by the protocol as stopped, not as a run that returned early. The rest is deferred
    // to the connection's thread: Stop() may be called from an event callback, inside Emit.
    Feed([](DriverProtocolState& protocol) { return protocol.OnStop(); }, Defer::kAll);
  }

  // The execution thread's way out (ExecutionSink::Push): true when the batch was queued.
  bool QueueTelemetry(const std::string& execution, Telemetry batch) {
    return Feed([&](DriverProtocolState& protocol) {
             return protocol.OnTelemetry(execution, std::move(batch));
           })
        .queued;
  }

 private:
  struct Frame {
    std::string text;
    bool telemetry = false;
  };

  // What Feed did that its caller needs to know.
  struct Fed {
    bool queued = false;   // a frame was queued (a telemetry batch may be dropped instead)
    bool run_arm = false;  // the protocol said RunArm
  };
  enum class Defer { kConnectionOnly, kAll };

  // ---- feeding the protocol ----

  // One event into the protocol, and its actions carried out: frames and the arm's `stop`
  // under the lock, in the protocol's order; the rest after it, on the connection's thread
  // (at once when this is it, else posted there). Events go to the log from here.
  Fed Feed(const std::function<DriverActions(DriverProtocolState&)>& event,
           Defer defer = Defer::kConnectionOnly) {
    Fed fed;
    DriverActions later;
    bool first_drop = false;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (DriverAction& action : event(protocol_)) {
        if (auto* send = std::get_if<SendText>(&action)) {
          fed.queued = QueueLocked(std::move(*send), &first_drop) || fed.queued;
        } else if (const auto* stop = std::get_if<SetArmStop>(&action)) {
          arm_stop_ = stop->stop;
        } else if (std::holds_alternative<RunArm>(action)) {
          fed.run_arm = true;
        } else {
          later.push_back(std::move(action));
        }
      }
    }
    if (first_drop) {
      log_.Emit(DriverEventKind::kWarning,
                "telemetry comes faster than the connection sends it: batches beyond " +
                    std::to_string(options_.max_queued_telemetry_bytes) +
                    " bytes queued are dropped");
    }
    const bool here = defer == Defer::kConnectionOnly && OnConnectionThread();
    for (DriverAction& action : later) {
      if (const auto* emit = std::get_if<EmitEvent>(&action); emit && defer != Defer::kAll) {
        log_.Emit(emit->event);
      } else if (here) {
        Perform(action);
      } else {
        net::post(ioc_, [this, action = std::move(action)]() mutable { Perform(action); });
      }
    }
    if (fed.queued) {
      if (here) {
        Flush();
      } else {
        PostFlush();
      }
    }
    return fed;
  }

  bool OnConnectionThread() { return ioc_.get_executor().running_in_this_thread(); }

  // The connection's thread.
  void Perform(DriverAction& action) {
    if (const auto* emit = std::get_if<EmitEvent>(&action)) return log_.Emit(emit->event);
    if (std::holds_alternative<DropConnection>(action)) return Finish();
    if (finished_) return;
    if (const auto* start = std::get_if<StartTimer>(&action)) return StartTimerOf(*start);
    if (const auto* cancel = std::get_if<CancelTimer>(&action)) {
      TimerOf(cancel->timer).cancel();
      return;
    }
    if (auto* execution = std::get_if<StartExecution>(&action)) {
      return StartWorker(std::move(execution->dispatch));
    }
    if (auto* close = std::get_if<CloseConnection>(&action)) return CloseGracefully(close->why);
  }

  net::steady_timer& TimerOf(ProtocolTimer timer) {
    return timer == ProtocolTimer::kWelcome ? welcome_timer_ : heartbeat_timer_;
  }

  void StartTimerOf(const StartTimer& start) {
    net::steady_timer& timer = TimerOf(start.timer);
    timer.expires_at(start.at);
    timer.async_wait([this, which = start.timer](beast::error_code ec) {
      if (ec || finished_) return;
      if (which == ProtocolTimer::kWelcome) {
        Feed([](DriverProtocolState& protocol) { return protocol.OnWelcomeTimer(); });
      } else {
        Feed([](DriverProtocolState& protocol) { return protocol.OnHeartbeatTimer(Clock::now()); });
      }
    });
  }

  void Lost(const std::string& why) {
    Feed([&why](DriverProtocolState& protocol) { return protocol.OnConnectionLost(why); });
  }

  // ---- connecting (the connection's thread) ----

  void Start() {
    Feed([](DriverProtocolState& protocol) { return protocol.OnStart(); });
    resolver_.async_resolve(
        url_.host, std::to_string(url_.port),
        [this](beast::error_code ec, const tcp::resolver::results_type& to) { OnResolve(ec, to); });
  }

  void OnResolve(beast::error_code ec, const tcp::resolver::results_type& endpoints) {
    if (finished_) return;
    if (ec) return Lost("cannot resolve " + url_.host + ": " + ec.message());
    beast::tcp_stream& stream = beast::get_lowest_layer(ws_);
    stream.expires_after(Seconds(options_.connect_timeout_s));
    stream.async_connect(endpoints, [this](beast::error_code connect_ec, const tcp::endpoint&) {
      OnConnect(connect_ec);
    });
  }

  void OnConnect(beast::error_code ec) {
    if (finished_) return;
    if (ec) {
      return Lost("cannot connect to " + url_.Authority() + ": " +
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
    ws_.async_handshake(upgrade_response_, url_.Authority(), kConnectPath,
                        [this](beast::error_code handshake_ec) { OnHandshake(handshake_ec); });
  }

  void OnHandshake(beast::error_code ec) {
    if (finished_) return;
    if (ec == websocket::error::upgrade_declined) {
      Feed([this](DriverProtocolState& protocol) {
        return protocol.OnUpgradeDeclined(upgrade_response_.result_int(), upgrade_response_.body());
      });
      return;
    }
    if (ec) {
      return Lost("the WebSocket upgrade at " + url_.WebSocketUrl() + " failed: " + ec.message());
    }
    Feed([](DriverProtocolState& protocol) { return protocol.OnUpgraded(Clock::now()); });
    Read();
  }

  // ---- reading (the connection's thread) ----

  void Read() {
    ws_.async_read(buffer_, [this](beast::error_code ec, std::size_t /*bytes*/) { OnRead(ec); });
  }

  void OnRead(beast::error_code ec) {
    if (finished_) return;
    if (ec) {
      if (ec == websocket::error::closed) {
        const std::string reason(ws_.reason().reason.c_str());
        return Lost("the daemon closed the connection" +
                    (reason.empty() ? std::string() : " (" + reason + ")"));
      }
      if (ec == beast::error::timeout) {
        return Lost("nothing heard from the daemon for " +
                    FormatSeconds(options_.silence_timeout_s));
      }
      return Lost("the connection broke: " + ec.message());
    }
    const bool text = ws_.got_text();
    const std::string frame = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (text) {
      Feed(
          [&frame](DriverProtocolState& protocol) { return protocol.OnText(frame, Clock::now()); });
    } else {
      Feed([&frame](DriverProtocolState& protocol) { return protocol.OnBinary(frame.size()); });
    }
    if (!finished_) Read();
  }

  // ---- the execution thread ----

  // The connection's thread: one execution at a time (the protocol refuses a second one).
  void StartWorker(Dispatch dispatch) {
    // The previous execution's thread has returned, or is about to: the protocol ended it.
    JoinWorker();
    const std::string execution = dispatch.execution;
    worker_active_ = true;
    try {
      worker_ = std::thread([this, dispatch = std::move(dispatch)] {
        Execute(dispatch);
        worker_active_ = false;
      });
    } catch (const std::system_error& e) {
      worker_active_ = false;
      Feed([&](DriverProtocolState& protocol) {
        return protocol.OnExecutionNotStarted(execution, e.what());
      });
    }
  }

  void Execute(const Dispatch& dispatch) {
    CheckOutcome check;
    try {
      check = arm_.CheckDispatch(dispatch);
    } catch (const std::exception& e) {
      check =
          CheckOutcome::Refuse(kRefusedInvalid, std::string("the arm's check threw: ") + e.what());
    } catch (...) {
      check = CheckOutcome::Refuse(kRefusedInvalid, "the arm's check threw");
    }
    const Fed checked = Feed([&](DriverProtocolState& protocol) {
      return protocol.OnCheckDone(dispatch, std::move(check));
    });
    if (!checked.run_arm) return;

    ExecutionSink sink(*this, dispatch.execution);
    ExecutionReport result;
    try {
      result = arm_.Run(dispatch, sink, arm_stop_);
    } catch (const std::exception& e) {
      result = ExecutionReport::Failed(std::string("the arm's run threw: ") + e.what());
    } catch (...) {
      result = ExecutionReport::Failed("the arm's run threw");
    }
    Feed([&](DriverProtocolState& protocol) {
      return protocol.OnRunDone(dispatch.execution, std::move(result));
    });
  }

  void JoinWorker() {
    if (worker_.joinable()) worker_.join();
  }

  // ---- writing ----

  // Under mutex_. A telemetry batch beyond the bound of what waits is dropped (`*first_drop`
  // the first time); false then.
  bool QueueLocked(SendText send, bool* first_drop) {
    if (send.telemetry) {
      if (queued_telemetry_bytes_ + send.text.size() > options_.max_queued_telemetry_bytes) {
        *first_drop = dropped_telemetry_++ == 0;
        return false;
      }
      queued_telemetry_bytes_ += send.text.size();
    }
    outbox_.push_back({std::move(send.text), send.telemetry});
    return true;
  }

  // From another thread: have the connection's thread write.
  void PostFlush() {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (flush_posted_) return;
      flush_posted_ = true;
    }
    net::post(ioc_, [this] { Flush(); });
  }

  void Flush() {
    if (writing_ || finished_) return;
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
      if (closing_ && !close_started_) StartClose();
      return;
    }
    in_flight_ = std::move(frame.text);
    writing_ = true;
    ws_.text(true);
    ws_.async_write(net::buffer(in_flight_), [this](beast::error_code ec, std::size_t) {
      writing_ = false;
      if (finished_) return;
      if (ec) return Lost("the connection broke while writing: " + ec.message());
      Flush();
    });
  }

  // ---- ending (the connection's thread) ----

  // Write what is queued, then a normal close; the connection is lost when the daemon answers
  // it or after a grace period.
  void CloseGracefully(const std::string& why) {
    closing_ = true;
    close_timer_.expires_after(kCloseGrace);
    close_timer_.async_wait([this, why](beast::error_code ec) {
      if (!ec) Lost(why);
    });
    Flush();
  }

  void StartClose() {
    close_started_ = true;
    ws_.async_close(websocket::close_code::normal,
                    [this](beast::error_code /*ec*/) { Lost("closed"); });
  }

  void Finish() {
    if (finished_) return;
    finished_ = true;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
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

  // Outside the io_context's run: the protocol hears of it, and the socket goes here.
  void CloseAfterException(const std::string& what) {
    try {
      Feed([&what](DriverProtocolState& protocol) {
        return protocol.OnConnectionLost("internal error of the driver SDK: " + what);
      });
      Finish();
    } catch (...) {  // NOLINT(bugprone-empty-catch): the socket is dropped with the session
    }
  }

  const DriverOptions& options_;
  const ServerUrl url_;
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
  bool writing_ = false;
  bool closing_ = false;  // the protocol asked for a close: it starts when the outbox is empty
  bool close_started_ = false;
  bool finished_ = false;
  std::string in_flight_;  // the frame being written: its buffer must outlive the write

  // Shared by the threads, under mutex_.
  std::mutex mutex_;
  DriverProtocolState protocol_;
  std::deque<Frame> outbox_;
  std::size_t queued_telemetry_bytes_ = 0;
  int dropped_telemetry_ = 0;
  bool flush_posted_ = false;

  std::atomic<bool> arm_stop_{false};  // Arm::Run's `stop`, as the protocol sets it
  std::atomic<bool> worker_active_{false};
  std::thread worker_;
};

bool ExecutionSink::Push(Telemetry batch) {
  return session_.QueueTelemetry(execution_, std::move(batch));
}

}  // namespace

std::shared_ptr<DriverSession> DriverSession::Create(const DriverOptions& options, ServerUrl url,
                                                     std::string hello_text, Arm& arm,
                                                     EventLog& log) {
  return std::make_shared<BeastSession>(options, std::move(url), std::move(hello_text), arm, log);
}

}  // namespace springtune::drivers::detail
