// Private to the server: the daemon's side of one arm driver's connection (proto/DRIVERS.md)
// as a state machine without I/O. Frames in, actions out: the first message must be a hello,
// which the hub registers (or rejects); every later message goes to the hub; a frame that does
// not parse (or a binary one) breaks the protocol — before the hello it is answered `rejected`,
// after it the driver leaves the hub at once — and the connection is closed. The WebSocket
// session (driver_session.cpp) reads frames, feeds them here and carries out the actions, as in
// Beast's examples the session adapts and a pure part decides; the unit tests drive this class
// with messages alone. One connection's thread (its strand) feeds it: not thread-safe.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/error.hpp"

namespace springtune::server {

// ---- the actions, carried out in the order given ----

// Queue one text frame to the driver.
struct SendToDriver {
  std::string text;
};
// Register the hello with the DriverHub, then feed OnRegistered with the hub's answer.
struct RegisterDriver {
  proto::driver::Hello hello;
};
// Hand a message of the registered driver to DriverHub::OnMessage.
struct DeliverToHub {
  std::string name;
  proto::driver::DriverMessage message;
};
// DriverHub::Unregister: the driver is gone, or is not to be dispatched to again.
struct UnregisterDriver {
  std::string name;
  std::string why;
};
// Write what is queued (a rejection, say), then close the WebSocket normally.
struct CloseDriverConnection {
  std::string reason;
};
// A frame that broke the protocol, for the log (the session bounds how often it logs).
// `driver` is empty before a hello registered.
struct LogMalformedFrame {
  std::string driver;
  proto::Error error;
};

using DriverConnectionAction =
    std::variant<SendToDriver, RegisterDriver, DeliverToHub, UnregisterDriver,
                 CloseDriverConnection, LogMalformedFrame>;
using DriverConnectionActions = std::vector<DriverConnectionAction>;

class DriverConnectionState {
 public:
  DriverConnectionActions OnText(const std::string& text);
  DriverConnectionActions OnBinary(std::size_t bytes);
  // The hub's answer to RegisterDriver: a rejection, or none and the welcome to send.
  DriverConnectionActions OnRegistered(const std::optional<proto::driver::Rejected>& rejected,
                                       const proto::driver::Welcome& welcome);
  // The connection is gone (closed, broken, cut): a registered driver leaves the hub.
  DriverConnectionActions OnEnded(const std::string& why);

  // The name the driver registered under; empty before (or without) a registration.
  const std::string& name() const { return name_; }

 private:
  enum class Phase { kAwaitingHello, kRegistering, kRegistered, kClosing, kEnded };

  DriverConnectionActions OnMalformed(const proto::Error& error);
  static void Reject(const proto::driver::Rejected& rejected, const std::string& close_reason,
                     DriverConnectionActions* out);

  Phase phase_ = Phase::kAwaitingHello;
  std::string registering_;  // the hello's name, while the hub registers it
  std::string name_;         // registered: the hub knows the driver by it
};

}  // namespace springtune::server
