// The daemon's HTTP/1.1 front (Boost.Beast, split like Beast's advanced server example): a
// listener accepting on one address, and a session per connection that reads a request, hands
// it to the pure Router on the I/O thread (the router only reads and writes the store; solves
// run in worker processes) and writes the answer. Per connection: a read timeout, a header and
// a body limit (413 before the body is read; `Expect: 100-continue` honoured), and pipelining
// bounded to one request in flight (the next is read once the answer is written). A connection
// cap: connections beyond it get 503. GET /v1/jobs/{id}/events becomes a Server-Sent Events
// stream fed by JobEvents. Beast stays out of this header (pimpl).
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <string>

#include "springtune/server/driver_hub.hpp"
#include "springtune/server/job_events.hpp"
#include "springtune/server/metrics.hpp"
#include "springtune/server/router.hpp"

namespace springtune::server {

struct HttpServerOptions {
  std::size_t max_body = 1 << 20;  // bytes; 413 beyond
  std::size_t max_header = 16 * 1024;
  std::chrono::milliseconds read_timeout{30000};  // a request (or keep-alive idle) must arrive
  std::size_t max_connections = 1024;
  std::chrono::milliseconds stream_keepalive{15000};  // SSE comment interval
  int access_log_every = 1;                           // one request in this many is logged; 0: none
};

class HttpServer {
 public:
  // `drivers` (may be null) takes the arm drivers' WebSocket connections.
  HttpServer(HttpServerOptions options, Router& router, JobEvents& events, Metrics& metrics,
             DriverHub* drivers = nullptr);
  ~HttpServer();
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // Binds and listens; returns the bound "host:port" (port 0 picks a free one). Throws
  // std::runtime_error naming the address when it cannot.
  std::string Listen(const std::string& host, unsigned short port);
  // Starts `threads` I/O threads.
  void Run(int threads);
  // Closes the listening socket; open connections go on.
  void StopAccepting();
  // Ends every connection and joins the I/O threads.
  void Stop();
  std::size_t connections() const;

  struct Impl;  // public only so that the sessions in the .cpp can name it

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace springtune::server
