// The daemon's protocol decisions for one driver connection (driver_connection_state.hpp).
#include "driver_connection_state.hpp"

#include <utility>

namespace springtune::server {

namespace driver = proto::driver;

DriverConnectionActions DriverConnectionState::OnText(const std::string& text) {
  // While closing, what comes is not answered (nor, registering, can anything come).
  if (phase_ != Phase::kAwaitingHello && phase_ != Phase::kRegistered) return {};
  driver::Parsed<driver::DriverMessage> parsed = driver::ParseDriverMessage(text);
  if (!parsed.ok()) {
    return OnMalformed(parsed.error
                           ? *parsed.error
                           : proto::Error{"invalid_value", "the message does not parse", ""});
  }
  DriverConnectionActions out;
  if (phase_ == Phase::kRegistered) {
    out.emplace_back(DeliverToHub{name_, std::move(*parsed.message)});
    return out;
  }
  auto* hello = std::get_if<driver::Hello>(&*parsed.message);
  if (hello == nullptr) {
    Reject(driver::Rejected{"invalid_hello", "the first message must be a hello"}, "no hello",
           &out);
    phase_ = Phase::kClosing;
    return out;
  }
  phase_ = Phase::kRegistering;
  registering_ = hello->name;
  out.emplace_back(RegisterDriver{std::move(*hello)});
  return out;
}

DriverConnectionActions DriverConnectionState::OnBinary(std::size_t bytes) {
  if (phase_ != Phase::kAwaitingHello && phase_ != Phase::kRegistered) return {};
  (void)bytes;  // proto/DRIVERS.md: text frames only, whatever the size
  return OnMalformed(proto::Error{"invalid_value", "a binary frame: messages are text frames", ""});
}

DriverConnectionActions DriverConnectionState::OnRegistered(
    const std::optional<driver::Rejected>& rejected, const driver::Welcome& welcome) {
  DriverConnectionActions out;
  if (phase_ != Phase::kRegistering) return out;
  if (rejected) {
    Reject(*rejected, rejected->reason, &out);
    phase_ = Phase::kClosing;
    return out;
  }
  name_ = std::exchange(registering_, std::string());
  phase_ = Phase::kRegistered;
  out.emplace_back(SendToDriver{driver::Serialize(driver::DaemonMessage(welcome))});
  return out;
}

DriverConnectionActions DriverConnectionState::OnEnded(const std::string& why) {
  DriverConnectionActions out;
  if (phase_ == Phase::kEnded) return out;
  if (phase_ == Phase::kRegistered) out.emplace_back(UnregisterDriver{name_, why});
  phase_ = Phase::kEnded;
  return out;
}

DriverConnectionActions DriverConnectionState::OnMalformed(const proto::Error& error) {
  DriverConnectionActions out;
  out.emplace_back(LogMalformedFrame{name_, error});
  if (phase_ == Phase::kAwaitingHello) {  // not even a valid hello: say why, then close
    Reject(driver::Rejected{error.code == "protocol_version" ? "protocol_version" : "invalid_hello",
                            error.message},
           "invalid hello", &out);
  } else {
    // A driver that broke the protocol is not dispatched to again: out of the hub now, not
    // when its heartbeats are missed.
    out.emplace_back(UnregisterDriver{name_, "it broke the protocol: " + error.message});
    out.emplace_back(CloseDriverConnection{"protocol error"});
  }
  phase_ = Phase::kClosing;
  return out;
}

void DriverConnectionState::Reject(const driver::Rejected& rejected,
                                   const std::string& close_reason, DriverConnectionActions* out) {
  out->emplace_back(SendToDriver{driver::Serialize(driver::DaemonMessage(rejected))});
  out->emplace_back(CloseDriverConnection{close_reason});
}

}  // namespace springtune::server
