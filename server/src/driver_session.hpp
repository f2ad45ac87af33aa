// Private to the server: one arm driver's WebSocket connection (GET /v1/drivers/connect,
// proto/DRIVERS.md). It accepts the upgrade, expects a hello first, registers the driver with
// the DriverHub and hands it every later message; it is the hub's DriverLink for sending. Every
// frame is parsed with proto's driver parser: a malformed hello is answered `rejected`; a
// malformed message (or a binary frame) after it breaks the protocol, and the driver is dropped
// from the hub at once and its connection closed. Messages go out in order from a queue on the
// connection's strand.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>

#include "springtune/server/driver_hub.hpp"

namespace springtune::server {

class DriverSession : public DriverLink, public std::enable_shared_from_this<DriverSession> {
 public:
  using Request = boost::beast::http::request<boost::beast::http::string_body>;
  // `slot` is the HTTP server's count of open sockets, held for as long as this one is open.
  DriverSession(boost::asio::ip::tcp::socket&& socket, DriverHub& hub, std::shared_ptr<void> slot);
  void Start(const Request& request);

  void Send(std::string text) override;
  void Close(const std::string& reason) override;

 private:
  void Read();
  void OnFrame(const std::string& text, bool binary);
  void WriteNext();
  void Ended(const std::string& why);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  DriverHub& hub_;
  std::deque<std::string> outbox_;
  bool writing_ = false;
  bool closing_ = false;
  bool ended_ = false;
  std::string name_;  // set once registered
  std::string peer_;
  std::shared_ptr<void> slot_;
};

}  // namespace springtune::server
