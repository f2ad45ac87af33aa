// The loopback test server (test_server.hpp), synchronous Beast on its own thread.
#include "test_server.hpp"

#include <sys/socket.h>

#include <boost/asio/write.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/chunk_encode.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/parser.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/write.hpp>
#include <cctype>

namespace springtune::client::testing {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

template <typename Message>
void SetHeaders(Message& message, const CannedResponse& canned) {
  message.set(http::field::server, "springtune-test-server");
  message.set(http::field::content_type, canned.content_type);
  for (const auto& [name, value] : canned.headers) message.set(name, value);
  message.keep_alive(!canned.close);
}

}  // namespace

TestServer::TestServer(Handler handler, bool before_body)
    : handler_(std::move(handler)),
      before_body_(before_body),
      acceptor_(ioc_, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0)) {
  port_ = acceptor_.local_endpoint().port();
  thread_ = std::thread([this] { Run(); });
}

TestServer::~TestServer() {
  stopping_ = true;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (current_fd_ >= 0) ::shutdown(current_fd_, SHUT_RDWR);
  }
  // Wake the blocking accept with a connection of our own.
  net::io_context ioc;
  tcp::socket wake(ioc);
  beast::error_code ignored;
  wake.connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port_), ignored);
  thread_.join();
}

std::string TestServer::url() const { return "http://127.0.0.1:" + std::to_string(port_); }

std::vector<RecordedRequest> TestServer::requests() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return requests_;
}

void TestServer::Run() {
  while (!stopping_) {
    tcp::socket socket(ioc_);
    beast::error_code ec;
    acceptor_.accept(socket, ec);
    if (ec || stopping_) break;
    const int connection = ++connections_;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      current_fd_ = socket.native_handle();
    }
    Serve(socket, connection);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      current_fd_ = -1;
    }
    socket.shutdown(tcp::socket::shutdown_both, ec);
    socket.close(ec);
  }
}

void TestServer::Serve(tcp::socket& socket, int connection) {
  beast::flat_buffer buffer;
  for (;;) {
    beast::error_code ec;
    http::request_parser<http::string_body> parser;
    parser.body_limit(std::uint64_t{64} << 20);
    if (before_body_) {
      http::read_header(socket, buffer, parser, ec);
    } else {
      http::read(socket, buffer, parser, ec);
    }
    if (ec) return;  // the client closed, or the test is over
    const http::request<http::string_body>& request = parser.get();
    RecordedRequest recorded;
    recorded.method = std::string(request.method_string());
    recorded.target = std::string(request.target());
    for (const auto& field : request) {
      recorded.headers[Lower(std::string(field.name_string()))] = std::string(field.value());
    }
    recorded.body = request.body();
    recorded.connection = connection;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      requests_.push_back(recorded);
    }
    const CannedResponse canned = handler_(recorded);
    std::this_thread::sleep_for(canned.stall);

    if (canned.chunks.empty()) {
      http::response<http::string_body> response{static_cast<http::status>(canned.status), 11};
      SetHeaders(response, canned);
      response.body() = canned.body;
      response.prepare_payload();
      http::write(socket, response, ec);
    } else {
      http::response<http::empty_body> response{static_cast<http::status>(canned.status), 11};
      SetHeaders(response, canned);
      response.chunked(true);
      http::response_serializer<http::empty_body> serializer{response};
      http::write_header(socket, serializer, ec);
      for (std::size_t i = 0; i < canned.chunks.size() && !ec; ++i) {
        if (i > 0) std::this_thread::sleep_for(canned.chunk_pause);
        net::write(socket, http::make_chunk(net::buffer(canned.chunks[i])), ec);
      }
      if (!ec) net::write(socket, http::make_chunk_last(), ec);
    }
    if (ec || canned.close || canned.drop || before_body_) return;
  }
}

std::uint16_t UnusedPort() {
  net::io_context ioc;
  tcp::acceptor acceptor(ioc, tcp::endpoint(net::ip::make_address("127.0.0.1"), 0));
  return acceptor.local_endpoint().port();
}

}  // namespace springtune::client::testing
