// Private to the server: one arm driver's WebSocket connection (GET /v1/drivers/connect,
// proto/DRIVERS.md). It accepts the upgrade, reads frames into DriverConnectionState (which
// decides: hello first, registration with the DriverHub, what a malformed frame gets) and carries
// out what that answers; it is the hub's DriverLink for sending. Messages go out in order from a
// queue on the connection's strand.
#pragma once

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <memory>
#include <string>

#include "driver_connection_state.hpp"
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
  void Apply(DriverConnectionActions actions);
  void WriteNext();
  void Ended(const std::string& why);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  DriverHub& hub_;
  DriverConnectionState protocol_;
  std::deque<std::string> outbox_;
  bool writing_ = false;
  bool closing_ = false;
  bool ended_ = false;
  std::string peer_;
  std::shared_ptr<void> slot_;
};

}  // namespace springtune::server
