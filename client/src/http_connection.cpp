// The client's keep-alive connection (http_connection.hpp).
#include "http_connection.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/buffer_body.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/write.hpp>
#include <cstdio>
#include <limits>
#include <utility>

namespace springtune::client::detail {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// Runs the one asynchronous operation `start` begins to its end; see the header for why.
template <typename Start>
beast::error_code Await(net::io_context& ioc, Start&& start) {
  beast::error_code result = net::error::operation_aborted;
  start([&result](beast::error_code ec, auto&&...) { result = ec; });
  ioc.restart();
  ioc.run();
  return result;
}

std::string Describe(const Request& request) {
  return std::string(request.method_string()) + " " + std::string(request.target());
}

template <typename Message>
Answer FromHeader(const Message& message) {
  Answer answer;
  answer.status = static_cast<int>(message.result_int());
  answer.reason = std::string(message.reason());
  answer.content_type = std::string(message[http::field::content_type]);
  answer.retry_after = std::string(message[http::field::retry_after]);
  answer.request_id = std::string(message["X-Request-Id"]);
  return answer;
}

bool IsEventStream(const Answer& answer) {
  constexpr std::string_view kType = "text/event-stream";
  return answer.status == 200 && answer.content_type.compare(0, kType.size(), kType) == 0;
}

}  // namespace

std::string Seconds(std::chrono::milliseconds duration) {
  char text[32];
  const long long ms = duration.count();
  if (ms % 1000 == 0) {
    std::snprintf(text, sizeof text, "%lld s", ms / 1000);
  } else {
    std::snprintf(text, sizeof text, "%g s", static_cast<double>(ms) / 1000.0);
  }
  return text;
}

HttpConnection::HttpConnection(BaseUrl server, std::uint64_t max_body)
    : server_(std::move(server)), where_(server_.ToString()), max_body_(max_body) {}

void HttpConnection::Close() {
  beast::error_code ignored;
  stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
  stream_.close();
  buffer_.clear();
  open_ = false;
}

std::optional<ClientError> HttpConnection::Connect(Clock::time_point deadline,
                                                   std::chrono::milliseconds budget) {
  Close();
  // Resolving is blocking and not bounded by the deadline: the daemon's address is a literal
  // or a local name in every deployment we know, and getaddrinfo cannot be cancelled anyway.
  tcp::resolver resolver(ioc_);
  beast::error_code ec;
  const auto endpoints = resolver.resolve(server_.host, std::to_string(server_.port), ec);
  if (ec) {
    return ClientError{0, kUnreachable, "cannot resolve " + where_ + ": " + ec.message(), ""};
  }
  stream_.expires_at(deadline);
  ec = Await(ioc_, [&](auto handler) { stream_.async_connect(endpoints, std::move(handler)); });
  if (ec == beast::error::timeout) {
    return ClientError{0, kTimeout, "cannot connect to " + where_ + " within " + Seconds(budget),
                       ""};
  }
  if (ec)
    return ClientError{0, kUnreachable, "cannot connect to " + where_ + ": " + ec.message(), ""};
  // Requests are small and answered at once: no reason to let Nagle hold them back.
  stream_.socket().set_option(tcp::no_delay(true), ec);
  open_ = true;
  return std::nullopt;
}

bool HttpConnection::LooksAlive() {
  if (!open_ || buffer_.size() != 0) return false;  // leftovers: the stream is out of step
  tcp::socket& socket = stream_.socket();
  beast::error_code ec;
  socket.non_blocking(true, ec);
  if (ec) return false;
  char byte = 0;
  socket.receive(net::buffer(&byte, 1), tcp::socket::message_peek, ec);
  const bool idle = ec == net::error::would_block || ec == net::error::try_again;
  socket.non_blocking(false, ec);
  // Anything but "nothing to read": the server closed (end of file), reset, or sent bytes it
  // was not asked for. None of these connections can carry the next request.
  return idle && !ec;
}

ClientError HttpConnection::Failure(beast::error_code ec, const std::string& what,
                                    std::chrono::milliseconds budget, bool got_some,
                                    bool idle) const {
  if (ec == beast::error::timeout) {
    if (idle) {
      return {0, kTimeout, "no data from " + where_ + " for " + Seconds(budget) + " during " + what,
              ""};
    }
    return {0, kTimeout, "no answer from " + where_ + " to " + what + " within " + Seconds(budget),
            ""};
  }
  if (ec == http::error::body_limit) {
    return {0, kBadResponse,
            "the answer of " + where_ + " to " + what + " is larger than the limit of " +
                std::to_string(max_body_) + " bytes",
            ""};
  }
  const beast::error_code end_of_stream = http::error::end_of_stream;
  if (ec.category() == end_of_stream.category() && ec != http::error::end_of_stream &&
      ec != http::error::partial_message) {
    return {0, kBadResponse,
            where_ + " answered " + what + " with something that is not HTTP/1.1: " + ec.message(),
            ""};
  }
  if (!got_some) {
    return {0, kTransportError,
            where_ + " closed the connection without answering " + what + " (" + ec.message() + ")",
            ""};
  }
  return {0, kTransportError,
          "the connection to " + where_ + " broke during " + what + ": " + ec.message(), ""};
}

Outcome<Answer> HttpConnection::Exchange(const Request& request, std::chrono::milliseconds timeout,
                                         bool may_resend) {
  const std::string what = Describe(request);
  const auto deadline = Clock::now() + timeout;
  for (int attempt = 0;; ++attempt) {
    const bool reused = LooksAlive();
    if (!reused) {
      if (auto error = Connect(deadline, timeout)) return *error;
    }
    stream_.expires_at(deadline);
    beast::error_code ec =
        Await(ioc_, [&](auto handler) { http::async_write(stream_, request, std::move(handler)); });
    const bool write_failed = static_cast<bool>(ec);
    http::response_parser<http::string_body> parser;
    parser.body_limit(max_body_);
    // Read even after a failed write: a server may answer before it has read the whole request
    // and close (a 413 for a body over its limit), and that answer is the one to report.
    if (ec != beast::error::timeout) {
      const beast::error_code read = Await(ioc_, [&](auto handler) {
        http::async_read(stream_, buffer_, parser, std::move(handler));
      });
      if (!write_failed || !read) ec = read;
    }
    if (ec) {
      Close();
      const bool resend = reused && attempt == 0 && ec != beast::error::timeout &&
                          (write_failed || (may_resend && !parser.got_some()));
      if (resend) continue;
      return Failure(ec, what, timeout, parser.got_some(), false);
    }
    Answer answer = FromHeader(parser.get());
    answer.body = std::move(parser.get().body());
    if (write_failed || !parser.get().keep_alive()) Close();
    return answer;
  }
}

Outcome<Answer> HttpConnection::Stream(const Request& request,
                                       std::chrono::milliseconds idle_timeout,
                                       const BodySink& sink) {
  const std::string what = Describe(request);
  std::optional<http::response_parser<http::buffer_body>> parser;
  for (int attempt = 0;; ++attempt) {
    const bool reused = LooksAlive();
    if (!reused) {
      if (auto error = Connect(Clock::now() + idle_timeout, idle_timeout)) return *error;
    }
    stream_.expires_after(idle_timeout);
    beast::error_code ec =
        Await(ioc_, [&](auto handler) { http::async_write(stream_, request, std::move(handler)); });
    const bool write_failed = static_cast<bool>(ec);
    parser.emplace();
    // A stream has no length (non-streams are capped below). Not boost::none: Boost 1.74's
    // parser compares a Content-Length with the optional limit, and none counts as less.
    parser->body_limit(std::numeric_limits<std::uint64_t>::max());
    if (!ec) {
      stream_.expires_after(idle_timeout);
      ec = Await(ioc_, [&](auto handler) {
        http::async_read_header(stream_, buffer_, *parser, std::move(handler));
      });
    }
    if (!ec) break;
    Close();
    // A GET cannot run twice: resend whenever the reused connection gave no answer at all.
    if (reused && attempt == 0 && ec != beast::error::timeout &&
        (write_failed || !parser->got_some())) {
      continue;
    }
    return Failure(ec, what, idle_timeout, parser->got_some(), false);
  }

  Answer answer = FromHeader(parser->get());
  answer.streamed = IsEventStream(answer);
  char chunk[8192];
  while (!parser->is_done()) {
    parser->get().body().data = chunk;
    parser->get().body().size = sizeof chunk;
    stream_.expires_after(idle_timeout);
    beast::error_code ec = Await(ioc_, [&](auto handler) {
      http::async_read_some(stream_, buffer_, *parser, std::move(handler));
    });
    if (ec == http::error::need_buffer) ec = {};  // the chunk is full: hand it on
    if (ec) {
      Close();
      return Failure(ec, what, idle_timeout, true, true);
    }
    const std::size_t n = sizeof chunk - parser->get().body().size;
    if (n == 0) continue;
    if (answer.streamed) {
      if (!sink(std::string_view(chunk, n))) {
        Close();
        return answer;
      }
    } else {
      if (answer.body.size() + n > max_body_) {
        Close();
        return Failure(http::error::body_limit, what, idle_timeout, true, false);
      }
      answer.body.append(chunk, n);
    }
  }
  if (!parser->get().keep_alive()) Close();
  return answer;
}

}  // namespace springtune::client::detail
