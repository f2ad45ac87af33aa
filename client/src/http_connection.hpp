// One keep-alive HTTP/1.1 connection to the daemon, private to the client library (client.hpp
// says what callers see). Every operation is asynchronous on a private io_context run to
// completion, so the caller blocks as with Beast's synchronous calls: that is how a deadline is
// enforced, since beast::tcp_stream's expiry only applies to asynchronous operations and a
// blocking read cannot be timed out at all. Before a request reuses the connection, a peek
// tells whether the server has closed it meanwhile (the daemon drops idle keep-alive
// connections); the race that remains (the close arriving while the request is on its way) is
// met by sending once more on a new connection when that cannot run the request twice.
#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "springtune/client/base_url.hpp"
#include "springtune/client/outcome.hpp"

namespace springtune::client::detail {

using Request = boost::beast::http::request<boost::beast::http::string_body>;

struct Answer {
  int status = 0;
  std::string reason;
  std::string content_type;
  std::string retry_after;
  std::string request_id;  // X-Request-Id: the answer's line in the daemon's log
  std::string body;        // empty when streamed
  bool streamed = false;   // Stream: the body went to the sink
};

class HttpConnection {
 public:
  // Body bytes of an event stream as they arrive; false stops reading (and drops the
  // connection, which is then in the middle of a message).
  using BodySink = std::function<bool(std::string_view)>;

  HttpConnection(BaseUrl server, std::uint64_t max_body);
  HttpConnection(const HttpConnection&) = delete;
  HttpConnection& operator=(const HttpConnection&) = delete;

  // One request and its whole answer within `timeout`. `may_resend`: the request may be sent
  // again if its reused connection turns out closed before any answer came (a request that
  // failed while being written is resent regardless: the server cannot have run it).
  Outcome<Answer> Exchange(const Request& request, std::chrono::milliseconds timeout,
                           bool may_resend);

  // A request whose answer may be an endless stream: no overall deadline, but no wait for a
  // byte may last longer than `idle_timeout`. The body of a 200 `text/event-stream` answer goes
  // to `sink` as it comes; any other answer's body is collected into Answer::body.
  Outcome<Answer> Stream(const Request& request, std::chrono::milliseconds idle_timeout,
                         const BodySink& sink);

  void Close();

 private:
  std::optional<ClientError> Connect(std::chrono::steady_clock::time_point deadline,
                                     std::chrono::milliseconds budget);
  bool LooksAlive();
  ClientError Failure(boost::beast::error_code ec, const std::string& what,
                      std::chrono::milliseconds budget, bool got_some, bool idle) const;

  BaseUrl server_;
  std::string where_;  // "http://HOST:PORT"
  std::uint64_t max_body_;
  boost::asio::io_context ioc_;
  boost::beast::tcp_stream stream_{ioc_};
  boost::beast::flat_buffer buffer_;
  bool open_ = false;
};

// "30 s", "0.25 s": for messages.
std::string Seconds(std::chrono::milliseconds duration);

}  // namespace springtune::client::detail
