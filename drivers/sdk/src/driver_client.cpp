// The driver's outer loop (driver_client.hpp): describe the arm, run one session, and after a
// session that ended without a fatal error wait out the back-off and go again. The session
// (driver_session.cpp) does the protocol; this file only decides whether and when to retry,
// and makes Stop() reach whichever of the two the loop is in.
#include "springtune/drivers/driver_client.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <sstream>
#include <utility>

#include "driver_session.hpp"
#include "event_log.hpp"
#include "message_check.hpp"
#include "server_url.hpp"

namespace springtune::drivers {

class DriverClient::Impl {
 public:
  Impl(DriverOptions options, Arm& arm)
      : options_(std::move(options)), arm_(arm), log_(options_.on_event, options_.name) {}

  RunResult Run() {
    if (running_.exchange(true)) {
      return {kErrorInternal, "DriverClient::Run is already running on another thread"};
    }
    RunResult result;
    try {
      result = Loop();
    } catch (const std::exception& e) {
      result = {kErrorInternal, std::string("internal error of the driver SDK: ") + e.what()};
    } catch (...) {
      result = {kErrorInternal, "internal error of the driver SDK"};
    }
    running_ = false;
    return result;
  }

  void Stop() {
    std::shared_ptr<detail::DriverSession> session;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      stop_requested_ = true;
      session = session_;
    }
    wake_.notify_all();
    if (session) session->Stop();
  }

 private:
  RunResult Loop() {
    if (std::string error = options_.Validate(); !error.empty()) {
      return {kErrorInvalidOptions, "invalid driver options: " + error};
    }
    const detail::ServerUrl url = *detail::ParseServerUrl(options_.server).url;
    ReconnectBackoff backoff(options_.backoff);
    while (!StopRequested()) {
      std::string hello;
      if (RunResult error = DescribeArm(&hello); !error.ok()) return error;

      const std::shared_ptr<detail::DriverSession> session =
          detail::DriverSession::Create(options_, url, std::move(hello), arm_, log_);
      {
        // Registered and checked under one lock: a Stop() either sees the session or is seen.
        const std::lock_guard<std::mutex> lock(mutex_);
        if (stop_requested_) break;
        session_ = session;
      }
      const detail::SessionEnd end = session->Run();
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        session_.reset();
      }
      if (end.fatal) return *end.fatal;
      log_.Emit(DriverEventKind::kDisconnected, "disconnected: " + end.why);
      if (StopRequested()) break;

      if (end.welcomed) backoff.Reset();
      const double delay = backoff.Next();
      DriverEvent event;
      event.kind = DriverEventKind::kReconnecting;
      std::ostringstream message;
      message.precision(3);
      message << "reconnecting in " << delay << " s";
      event.message = message.str();
      event.delay_s = delay;
      log_.Emit(event);
      Wait(delay);
    }
    return {};
  }

  // The hello of this connection: the arm's description with the SDK's name and protocol,
  // checked by the protocol's parser before it goes anywhere.
  RunResult DescribeArm(std::string* text) {
    proto::driver::Hello hello;
    try {
      hello = arm_.Describe();
    } catch (const std::exception& e) {
      return {kErrorArm, std::string("the arm's Describe() threw: ") + e.what()};
    } catch (...) {
      return {kErrorArm, "the arm's Describe() threw"};
    }
    hello.protocol = proto::driver::kProtocolVersion;
    hello.name = options_.name;
    if (hello.software.empty()) hello.software = "springtune-driver-sdk";
    detail::CheckedText checked = detail::SerializeChecked(hello);
    if (!checked.text) {
      return {kErrorInvalidHello, "the arm's description is not a valid hello: " + checked.error};
    }
    *text = std::move(*checked.text);
    return {};
  }

  bool StopRequested() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return stop_requested_;
  }

  void Wait(double seconds) {
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::duration<double>(seconds),
                   [this] { return stop_requested_; });
  }

  const DriverOptions options_;
  Arm& arm_;
  detail::EventLog log_;
  std::atomic<bool> running_{false};

  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_requested_ = false;
  std::shared_ptr<detail::DriverSession> session_;
};

DriverClient::DriverClient(DriverOptions options, Arm& arm)
    : impl_(std::make_unique<Impl>(std::move(options), arm)) {}

DriverClient::~DriverClient() = default;

RunResult DriverClient::Run() { return impl_->Run(); }

void DriverClient::Stop() { impl_->Stop(); }

}  // namespace springtune::drivers
