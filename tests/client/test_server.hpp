// A tiny HTTP/1.1 server on 127.0.0.1, port 0, for the client's loopback tests: one thread,
// one connection at a time (the client holds at most one), every request answered by a canned
// response that the test's handler picks. It can answer chunked (an SSE stream, chunk by
// chunk, with pauses), stall, close with `Connection: close`, or close silently after an
// answer that promised keep-alive, the way a daemon drops an idle connection. It records the
// requests and counts the connections, so a test can tell a reused connection from a new one.
#pragma once

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace springtune::client::testing {

struct CannedResponse {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
  // Non-empty: a chunked answer, one HTTP chunk each, `body` unused.
  std::vector<std::string> chunks;
  std::chrono::milliseconds chunk_pause{0};  // before every chunk but the first
  std::vector<std::pair<std::string, std::string>> headers;
  std::chrono::milliseconds stall{0};  // before the answer
  bool close = false;                  // `Connection: close`, then close
  bool drop = false;                   // keep-alive promised, closed right after anyway
};

struct RecordedRequest {
  std::string method;
  std::string target;
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
  int connection = 0;  // 1 for the first connection accepted, 2 for the next, ...
};

class TestServer {
 public:
  using Handler = std::function<CannedResponse(const RecordedRequest&)>;

  // `before_body`: answer as soon as a request's header is in and close without reading its
  // body, as a server does with a body over its limit.
  explicit TestServer(Handler handler, bool before_body = false);
  TestServer(const TestServer&) = delete;
  TestServer& operator=(const TestServer&) = delete;
  ~TestServer();

  std::string url() const;  // http://127.0.0.1:PORT
  std::uint16_t port() const { return port_; }
  std::vector<RecordedRequest> requests() const;
  int connections() const { return connections_.load(); }

 private:
  void Run();
  void Serve(boost::asio::ip::tcp::socket& socket, int connection);

  Handler handler_;
  bool before_body_;
  boost::asio::io_context ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::uint16_t port_ = 0;
  std::atomic<bool> stopping_{false};
  std::atomic<int> connections_{0};
  mutable std::mutex mutex_;
  std::vector<RecordedRequest> requests_;
  int current_fd_ = -1;  // the connection being served, to shut it down on stop
  std::thread thread_;
};

// A port nothing listens on: bound, then closed at once.
std::uint16_t UnusedPort();

// `status` with `body` as JSON.
inline CannedResponse JsonResponse(int status, const nlohmann::json& body) {
  CannedResponse r;
  r.status = status;
  r.body = body.dump();
  return r;
}

// A 200 text/event-stream answer, chunked as given.
inline CannedResponse EventStream(std::vector<std::string> chunks) {
  CannedResponse r;
  r.content_type = "text/event-stream";
  r.headers = {{"Cache-Control", "no-cache"}};
  r.chunks = std::move(chunks);
  return r;
}

}  // namespace springtune::client::testing
