// One arm driver's WebSocket connection (driver_session.hpp).
#include "driver_session.hpp"

#include <spdlog/spdlog.h>

#include "log_budget.hpp"
#include "log_text.hpp"

namespace springtune::server {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace net = boost::asio;
namespace driver = proto::driver;

namespace {
// Shared by all connections: a peer reconnecting in a loop must not flood the log either.
LogBudget malformed_log;
}  // namespace

DriverSession::DriverSession(net::ip::tcp::socket&& socket, DriverHub& hub,
                             std::shared_ptr<void> slot)
    : ws_(std::move(socket)), hub_(hub), slot_(std::move(slot)) {
  beast::error_code ec;
  const auto remote = ws_.next_layer().socket().remote_endpoint(ec);
  peer_ = ec ? "?" : remote.address().to_string() + ":" + std::to_string(remote.port());
}

void DriverSession::Start(const Request& request) {
  beast::get_lowest_layer(ws_).expires_never();
  // Pings keep NATs open and find dead peers; the hub's heartbeats are the protocol's own check.
  ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
  ws_.read_message_max(64u << 20);
  ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
    if (ec) return self->Ended("upgrade failed: " + ec.message());
    self->Read();
  });
}

void DriverSession::Read() {
  ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
    if (ec) return self->Ended(ec == websocket::error::closed ? "closed" : ec.message());
    const std::string text = beast::buffers_to_string(self->buffer_.data());
    self->buffer_.consume(self->buffer_.size());
    self->OnFrame(text, !self->ws_.got_text());
    if (!self->closing_) self->Read();
  });
}

void DriverSession::OnFrame(const std::string& text, bool binary) {
  auto parsed = binary ? driver::Parsed<driver::DriverMessage>{} : driver::ParseDriverMessage(text);
  if (binary) {  // proto/DRIVERS.md: text frames only
    parsed.error = proto::Error{"invalid_value", "a binary frame: messages are text frames", ""};
  }
  if (!parsed.ok()) {
    std::uint64_t suppressed = 0;
    if (malformed_log.Allow(&suppressed)) {
      spdlog::warn("driver {} ({}): malformed message: {} at {}; connection closed{}",
                   name_.empty() ? "?" : LogText(name_), peer_, LogText(parsed.error->message),
                   LogText(parsed.error->path),
                   suppressed ? " (" + std::to_string(suppressed) + " more not logged)" : "");
    }
    if (name_.empty()) {  // not even a valid hello: say why, then close
      Send(driver::Serialize(driver::DaemonMessage(driver::Rejected{
          parsed.error->code == "protocol_version" ? "protocol_version" : "invalid_hello",
          parsed.error->message})));
      return Close("invalid hello");
    }
    // A driver that broke the protocol is not dispatched to again: out of the hub now, not
    // when its heartbeats are missed.
    hub_.Unregister(name_, this, "it broke the protocol: " + parsed.error->message);
    return Close("protocol error");
  }
  if (name_.empty()) {
    const auto* hello = std::get_if<driver::Hello>(&*parsed.message);
    if (hello == nullptr) {
      Send(driver::Serialize(driver::DaemonMessage(
          driver::Rejected{"invalid_hello", "the first message must be a hello"})));
      return Close("no hello");
    }
    if (const auto rejected = hub_.Register(*hello, shared_from_this())) {
      Send(driver::Serialize(driver::DaemonMessage(*rejected)));
      return Close(rejected->reason);
    }
    name_ = hello->name;
    Send(driver::Serialize(driver::DaemonMessage(hub_.Welcome())));
    return;
  }
  hub_.OnMessage(name_, *parsed.message);
}

void DriverSession::Send(std::string text) {
  net::post(ws_.get_executor(), [self = shared_from_this(), text = std::move(text)]() mutable {
    if (self->ended_) return;
    self->outbox_.push_back(std::move(text));
    self->WriteNext();
  });
}

void DriverSession::Close(const std::string& reason) {
  net::post(ws_.get_executor(), [self = shared_from_this(), reason] {
    self->closing_ = true;
    self->WriteNext();  // what is queued (a rejection, say) goes out first
    (void)reason;
  });
}

void DriverSession::WriteNext() {
  if (writing_ || ended_) return;
  if (outbox_.empty()) {
    if (!closing_) return;
    writing_ = true;
    ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](beast::error_code) {
      self->writing_ = false;
      self->Ended("closed by the daemon");
    });
    return;
  }
  writing_ = true;
  ws_.text(true);
  ws_.async_write(net::buffer(outbox_.front()),
                  [self = shared_from_this()](beast::error_code ec, std::size_t) {
                    self->writing_ = false;
                    self->outbox_.pop_front();  // Ended() keeps the message being written
                    if (ec) return self->Ended(ec.message());
                    self->WriteNext();
                  });
}

void DriverSession::Ended(const std::string& why) {
  if (ended_) return;
  ended_ = true;
  // The message being written stays until its write completes: the write reads from it, and
  // its completion pops it (dropping it here freed it under the write, and popped an empty
  // queue: a double free when a driver broke the protocol mid-write).
  while (outbox_.size() > (writing_ ? 1U : 0U)) outbox_.pop_back();
  if (!name_.empty()) hub_.Unregister(name_, this, why);
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

}  // namespace springtune::server
