// One arm driver's WebSocket connection (driver_session.hpp).
#include "driver_session.hpp"

#include <spdlog/spdlog.h>

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <variant>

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
    self->Apply(self->ws_.got_text() ? self->protocol_.OnText(text)
                                     : self->protocol_.OnBinary(text.size()));
    if (!self->closing_) self->Read();
  });
}

void DriverSession::Apply(DriverConnectionActions actions) {
  for (DriverConnectionAction& action : actions) {
    if (auto* send = std::get_if<SendToDriver>(&action)) {
      Send(std::move(send->text));
    } else if (auto* hello = std::get_if<RegisterDriver>(&action)) {
      const std::optional<driver::Rejected> rejected =
          hub_.Register(hello->hello, shared_from_this());
      Apply(protocol_.OnRegistered(rejected, hub_.Welcome()));
    } else if (const auto* deliver = std::get_if<DeliverToHub>(&action)) {
      hub_.OnMessage(deliver->name, deliver->message);
    } else if (const auto* leave = std::get_if<UnregisterDriver>(&action)) {
      hub_.Unregister(leave->name, this, leave->why);
    } else if (const auto* close = std::get_if<CloseDriverConnection>(&action)) {
      Close(close->reason);
    } else if (const auto* malformed = std::get_if<LogMalformedFrame>(&action)) {
      std::uint64_t suppressed = 0;
      if (malformed_log.Allow(&suppressed)) {
        spdlog::warn("driver {} ({}): malformed message: {} at {}; connection closed{}",
                     malformed->driver.empty() ? "?" : LogText(malformed->driver), peer_,
                     LogText(malformed->error.message), LogText(malformed->error.path),
                     suppressed ? " (" + std::to_string(suppressed) + " more not logged)" : "");
      }
    }
  }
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
  Apply(protocol_.OnEnded(why));
  beast::error_code ignored;
  beast::get_lowest_layer(ws_).socket().close(ignored);
}

}  // namespace springtune::server
