// A fake springtuned for the driver SDK's tests: a Beast WebSocket server on 127.0.0.1, port 0,
// that speaks the daemon's side of the flow of driver_client.hpp just far enough — checks the
// bearer token on the upgrade (401 otherwise), answers a hello with a welcome or a scripted
// rejection, records every message with its arrival time, and lets a test send any frame
// (valid or not) or drop the connection. It parses what it receives with the protocol's own
// ParseDriverMessage, as the real daemon does. The real daemon's end-to-end tests are
// elsewhere (tests/server); this one exists so the SDK can be tested without it.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers::testing {

using Clock = std::chrono::steady_clock;

struct FakeDaemonOptions {
  std::string token = "driver-secret";
  double heartbeat_s = 0.2;  // in the welcome
  int welcome_protocol = proto::driver::kProtocolVersion;
  // Answer every hello with this rejection (then close) instead of a welcome.
  std::optional<proto::driver::Rejected> reject;
  // The first N connections are cut (TCP, no close frame) as soon as their hello arrives.
  int drop_on_hello = 0;
};

struct Received {
  int connection = 0;  // 0-based, in the order of acceptance
  Clock::time_point at;
  std::string text;
  std::optional<proto::driver::DriverMessage> message;  // empty: it did not parse
  std::string error;                                    // why not

  template <typename T>
  const T* As() const {
    return message ? std::get_if<T>(&*message) : nullptr;
  }
};

struct ConnectionInfo {
  Clock::time_point accepted;
  std::optional<Clock::time_point> closed;  // when the server cut it, or saw it end
  std::string authorization;
  int status = 0;  // 101, or 401 for a wrong token
};

class FakeDaemon {
 public:
  explicit FakeDaemon(FakeDaemonOptions options = {});
  ~FakeDaemon();
  FakeDaemon(const FakeDaemon&) = delete;
  FakeDaemon& operator=(const FakeDaemon&) = delete;

  std::string url() const;  // http://127.0.0.1:PORT

  // The first message at or after index `from` that satisfies `match`, waiting up to
  // `timeout`; its index goes to `*index` when given.
  std::optional<Received> WaitFor(const std::function<bool(const Received&)>& match,
                                  std::chrono::milliseconds timeout, std::size_t from = 0,
                                  std::size_t* index = nullptr);
  template <typename T>
  std::optional<Received> WaitForType(std::chrono::milliseconds timeout, std::size_t from = 0,
                                      std::size_t* index = nullptr) {
    return WaitFor([](const Received& r) { return r.As<T>() != nullptr; }, timeout, from, index);
  }
  bool WaitForConnections(int count, std::chrono::milliseconds timeout);

  std::vector<Received> Messages() const;
  std::vector<ConnectionInfo> Connections() const;

  // To the newest connection that is open.
  void Send(const proto::driver::DaemonMessage& message);
  void SendText(const std::string& text, bool binary = false);
  // Cut the newest connection: TCP closed, no close frame (a crashed daemon, a cable).
  void Drop();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace springtune::drivers::testing
