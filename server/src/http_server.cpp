// The Beast listener and sessions (http_server.hpp).
#include "springtune/server/http_server.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "beast_request.hpp"
#include "driver_session.hpp"
#include "log_budget.hpp"
#include "log_text.hpp"

namespace springtune::server {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;

// Sessions and handlers point at the Impl by raw pointer: it outlives them, since the
// io_context, whose destructor destroys the pending handlers, is its last member to go.
struct HttpServer::Impl {
  Impl(HttpServerOptions o, Router& r, JobEvents& e, Metrics& m, DriverHub* d)
      : options(o), router(r), events(e), metrics(m), drivers(d), acceptor(net::make_strand(ioc)) {
    std::random_device device;
    request_prefix = device() & 0xffffff;
  }

  void Accept();
  void AcceptAfterPause(beast::error_code ec);
  std::string NextRequestId() {
    char id[24];
    std::snprintf(id, sizeof id, "%06x-%llx", request_prefix,
                  static_cast<unsigned long long>(++request_counter));
    return id;
  }

  HttpServerOptions options;
  Router& router;
  JobEvents& events;
  Metrics& metrics;
  DriverHub* drivers;
  std::atomic<std::size_t> connections{0};
  LogBudget accept_log;
  // After EMFILE/ENFILE: accepting again at once would fail again at once (a spinning loop).
  std::optional<net::steady_timer> accept_pause;
  Clock::duration accept_backoff{};
  std::atomic<std::uint64_t> request_counter{0};
  std::atomic<std::uint64_t> access_log_counter{0};
  unsigned request_prefix = 0;
  net::io_context ioc;
  tcp::acceptor acceptor;
  std::vector<std::thread> threads;
  std::optional<net::executor_work_guard<net::io_context::executor_type>> work;
};

namespace {

// The `status` of a state event's data, the `iteration` of a progress event's (empty, -1 when
// the data has none).
std::string StatusOf(const std::string& data) {
  const auto doc = nlohmann::json::parse(data, nullptr, false);
  if (!doc.is_object() || !doc.contains("status") || !doc["status"].is_string()) return "";
  return doc["status"].get<std::string>();
}

long IterationOf(const std::string& data) {
  const auto doc = nlohmann::json::parse(data, nullptr, false);
  if (!doc.is_object() || !doc.contains("iteration") || !doc["iteration"].is_number_integer()) {
    return -1;
  }
  return doc["iteration"].get<long>();
}

bool IsFinalStatus(const std::string& status) {
  const auto state = JobStateFromString(status);
  return state && IsFinal(*state);
}

std::string SseFrame(const std::string& event, const std::string& data) {
  return "event: " + event + "\ndata: " + data + "\n\n";
}

// One open socket in HttpServer::Impl::connections, for as long as something holds it: the
// session, and after an upgrade the driver's WebSocket session.
class ConnectionSlot {
 public:
  explicit ConnectionSlot(std::atomic<std::size_t>& count) : count_(count) { ++count_; }
  ~ConnectionSlot() { --count_; }
  ConnectionSlot(const ConnectionSlot&) = delete;
  ConnectionSlot& operator=(const ConnectionSlot&) = delete;

 private:
  std::atomic<std::size_t>& count_;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket&& socket, HttpServer::Impl* server, bool over_capacity)
      : stream_(std::move(socket)),
        server_(server),
        over_capacity_(over_capacity),
        slot_(std::make_shared<ConnectionSlot>(server->connections)),
        keepalive_(stream_.get_executor()),
        poll_(stream_.get_executor()),
        peer_watch_(512) {}

  void Start() {
    net::dispatch(stream_.get_executor(), [self = shared_from_this()] {
      if (self->over_capacity_) return self->RefuseOverCapacity();
      self->ReadHeader();
    });
  }

 private:
  // --- plain request / response --------------------------------------------------------------
  void ReadHeader() {
    parser_.emplace();
    parser_->header_limit(static_cast<std::uint32_t>(server_->options.max_header));
    parser_->body_limit(server_->options.max_body);
    stream_.expires_after(server_->options.read_timeout);
    http::async_read_header(
        stream_, buffer_, *parser_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnHeader(ec); });
  }

  void OnHeader(beast::error_code ec) {
    if (ec) return OnReadError(ec);
    started_ = Clock::now();
    auto& req = parser_->get();
    const auto length = parser_->content_length();
    if (length && *length > server_->options.max_body) return RejectTooLarge();
    if (beast::iequals(req[http::field::expect], "100-continue")) {
      // A client without the right token must not be invited to send its body.
      if (auto denied = server_->router.Preauthorize(RequestOf(req, false))) {
        return Send(std::move(*denied), std::string(req.method_string()), std::string(req.target()),
                    false);
      }
      auto cont = std::make_shared<http::response<http::empty_body>>(http::status::continue_,
                                                                     req.version());
      http::async_write(stream_, *cont,
                        [self = shared_from_this(), cont](beast::error_code ec2, std::size_t) {
                          if (ec2) return self->Close();
                          self->ReadBody();
                        });
      return;
    }
    ReadBody();
  }

  void ReadBody() {
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (ec) return self->OnReadError(ec);
                       self->Handle();
                     });
  }

  void OnReadError(beast::error_code ec) {
    if (ec == http::error::end_of_stream || ec == net::error::eof || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset) {
      return Close();
    }
    if (ec == http::error::body_limit) return RejectTooLarge();
    if (ec.category() == http::make_error_code(http::error::bad_target).category() ||
        ec == http::error::header_limit) {
      started_ = Clock::now();
      HttpResponse r = ErrorResponse(
          ec == http::error::header_limit ? ErrorCode::kHeadersTooLarge : ErrorCode::kBadRequest,
          "malformed HTTP request: " + ec.message());
      return Send(std::move(r), "-", "-", false);
    }
    Close();
  }

  void RejectTooLarge() {
    started_ = Clock::now();
    HttpResponse r =
        ErrorResponse(ErrorCode::kPayloadTooLarge, "the request body is larger than the limit of " +
                                                       std::to_string(server_->options.max_body) +
                                                       " bytes (springtuned --max-body)");
    const auto& req = parser_->get();
    Send(std::move(r), std::string(req.method_string()), std::string(req.target()), false);
  }

  // Beyond --max-connections the answer goes out at once, before any request is read, and the
  // socket is closed soon after: a refused connection must not hold a descriptor for the read
  // timeout.
  void RefuseOverCapacity() {
    HttpResponse response = ErrorResponse(ErrorCode::kUnavailable,
                                          "the daemon has its maximum of " +
                                              std::to_string(server_->options.max_connections) +
                                              " connections open; retry later");
    response.headers.emplace_back("Retry-After", "1");
    drain_for_ = std::chrono::milliseconds(500);
    Send(std::move(response), "-", "-", false);
  }

  void Handle() {
    auto req = parser_->release();
    HttpRequest request = RequestOf(req, true);
    HttpResponse response;
    try {
      response = server_->router.Route(request);
    } catch (const std::exception& e) {
      spdlog::error("request {} {}: {}", LogText(request.method), LogText(request.target),
                    e.what());
      response = ErrorResponse(ErrorCode::kInternal, std::string("the daemon failed: ") + e.what());
    }
    if (!response.stream_job.empty()) return StartStream(request, response.stream_job);
    if (response.stream_all) return StartStream(request, JobEvents::kAllJobs);
    if (response.upgrade_driver && server_->drivers != nullptr) {
      const std::string problem = HandshakeProblem(req);
      if (problem.empty()) {
        Log(server_->NextRequestId(), request.method, request.target, 101);
        std::make_shared<DriverSession>(stream_.release_socket(), *server_->drivers, slot_)
            ->Start(req);
        return;
      }
      response = ErrorResponse(ErrorCode::kUpgradeRequired,
                               problem +
                                   " (arm drivers connect here over WebSocket, "
                                   "proto/DRIVERS.md)");
      response.headers.emplace_back("Upgrade", "websocket");
      response.headers.emplace_back("Sec-WebSocket-Version", "13");
      return Send(std::move(response), request.method, request.target, false);
    }
    Send(std::move(response), request.method, request.target, req.keep_alive());
  }

  void Send(HttpResponse r, const std::string& method, const std::string& target, bool keep_alive) {
    const std::string id = server_->NextRequestId();
    Log(id, method, target, r.status);
    const std::string& body = r.Body();
    auto fill = [&](auto& res) {
      res.result(static_cast<unsigned>(r.status));
      res.version(11);
      res.set(http::field::server, "springtuned");
      if (!r.content_type.empty()) res.set(http::field::content_type, r.content_type);
      res.set("X-Request-Id", id);
      for (const auto& [name, value] : r.headers) res.set(name, value);
      res.keep_alive(keep_alive);
    };
    if (method == "HEAD") {
      // The GET's header, its Content-Length included, and no body (RFC 9110 §9.3.2).
      auto res = std::make_shared<http::response<http::empty_body>>();
      fill(*res);
      if (r.status != 304) res->content_length(body.size());
      return Write(std::move(res), nullptr);
    }
    if (r.shared_body) {
      // The cached document's own bytes: Beast writes them from where they are.
      auto res = std::make_shared<http::response<http::span_body<const char>>>();
      fill(*res);
      res->body() = {r.shared_body->data(), r.shared_body->size()};
      res->prepare_payload();
      return Write(std::move(res), std::move(r.shared_body));
    }
    auto res = std::make_shared<http::response<http::string_body>>();
    fill(*res);
    res->body() = std::move(r.body);
    res->prepare_payload();
    Write(std::move(res), nullptr);
  }

  // `keep` holds the bytes a span body points at until the write is done.
  template <typename Response>
  void Write(std::shared_ptr<Response> res, std::shared_ptr<const std::string> keep) {
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res, keep = std::move(keep)](beast::error_code ec,
                                                                               std::size_t) {
                        if (ec) return self->Close();
                        if (!res->keep_alive()) return self->Drain();
                        self->ReadHeader();
                      });
  }

  void Log(const std::string& id, const std::string& method, const std::string& target,
           int status) {
    server_->metrics.CountRequest(status);
    const int every = server_->options.access_log_every;
    // Sampled: one request in `every` (0: none) reaches the log, so that a stream of polls
    // neither floods it nor keeps its thread busy.
    if (every <= 0 || server_->access_log_counter++ % static_cast<std::uint64_t>(every) != 0) {
      return;
    }
    const double ms = std::chrono::duration<double, std::milli>(Clock::now() - started_).count();
    spdlog::info("{} {} {} {} {:.2f} ms", id, LogText(method), LogText(target), status, ms);
  }

  // After an answer that ends the connection: stop sending, and read (and drop) what the peer
  // still sends for a moment, so that it reads the answer instead of a reset.
  void Drain() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    stream_.expires_after(drain_for_);
    drain_.resize(16384);
    stream_.async_read_some(net::buffer(drain_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t n) {
                              self->drained_ += n;
                              if (ec || self->drained_ > (16u << 20)) return self->Close();
                              self->Drain();
                            });
  }

  void Close() {
    beast::error_code ignored;
    keepalive_.cancel();
    poll_.cancel();
    subscription_.reset();
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.socket().close(ignored);
  }

  // --- Server-Sent Events --------------------------------------------------------------------
  // One job's events (ending after its final state), or with kAllJobs every job's state
  // changes (never ending; it opens with an `event: ready`).
  void StartStream(const HttpRequest& request, const std::string& job) {
    all_jobs_ = job == JobEvents::kAllJobs;
    auto executor = stream_.get_executor();
    std::weak_ptr<Session> weak = shared_from_this();
    // Subscribe before the snapshot, so that no change between the two is lost.
    subscription_ = server_->events.Subscribe(
        job, [weak, executor](const std::string& event, const std::string& data) {
          net::post(executor, [weak, event, data] {
            if (auto self = weak.lock()) self->Push(event, data);
          });
        });
    const auto snapshot =
        all_jobs_ ? std::optional<std::string>("{}") : server_->router.StateEventOf(job);
    const std::string id = server_->NextRequestId();
    Log(id, request.method, request.target, snapshot ? 200 : 404);
    if (!snapshot) {
      subscription_.reset();
      HttpResponse gone = ErrorResponse(ErrorCode::kNotFound, "no job " + job);
      return Send(std::move(gone), request.method, request.target, false);
    }
    sse_response_.emplace(http::status::ok, 11);
    sse_response_->set(http::field::server, "springtuned");
    sse_response_->set(http::field::content_type, "text/event-stream");
    sse_response_->set(http::field::cache_control, "no-cache");
    sse_response_->set("X-Request-Id", id);
    sse_response_->keep_alive(false);
    sse_response_->chunked(true);
    sse_serializer_.emplace(*sse_response_);
    stream_.expires_never();
    writing_ = true;
    http::async_write_header(stream_, *sse_serializer_,
                             [self = shared_from_this(), job](beast::error_code ec, std::size_t) {
                               self->writing_ = false;
                               if (ec) return self->Close();
                               self->WatchPeer();
                               self->ScheduleKeepAlive();
                               if (!self->all_jobs_) self->SchedulePoll(job);
                               self->WriteNext();
                             });
    Push(all_jobs_ ? "ready" : "state", *snapshot);
  }

  void Push(const std::string& event, const std::string& data) {
    if (ending_) return;  // the final state went out: later duplicates are dropped
    if (!all_jobs_ && event == "state") {
      // The same change may come twice, from this daemon's events and from the store's poll.
      const std::string status = StatusOf(data);
      if (status == last_status_) return;
      // A job moves back to queued only when a stopping daemon hands its solve back; a
      // `queued` after the snapshot said running is the submit's own, late (job_events.hpp).
      if (status == "queued" && !last_status_.empty()) return;
      last_status_ = status;
      if (IsFinalStatus(status)) ending_ = true;
    }
    if (!all_jobs_ && event == "progress")
      last_iteration_ = std::max(last_iteration_, IterationOf(data));
    outbox_.push_back(SseFrame(event, data));
    WriteNext();
  }

  // A job's stream hears this daemon's events at once; once a second it also reads the stored
  // job, so that a job another daemon solves (a shared PostgreSQL store) is followed to its end,
  // its stored progress included (stored every 250 ms there, so only when it moved forward).
  void SchedulePoll(const std::string& job) {
    poll_.expires_after(std::chrono::seconds(1));
    poll_.async_wait([self = shared_from_this(), job](beast::error_code ec) {
      if (ec || self->ending_ || self->closed_) return;
      std::optional<Router::StoredJob> stored;
      try {
        stored = self->server_->router.StoredJobOf(job);
      } catch (const std::exception& e) {
        spdlog::warn("event stream of job {}: the store failed: {}", job, e.what());
      }
      if (stored) {
        if (stored->status == "running" && IterationOf(stored->progress) > self->last_iteration_) {
          self->Push("progress", stored->progress);
        }
        self->Push("state", stored->state_event);
      }
      self->SchedulePoll(job);
    });
  }

  void WriteNext() {
    if (writing_ || closed_) return;
    if (outbox_.empty()) {
      if (!ending_) return;
      closed_ = true;
      keepalive_.cancel();
      poll_.cancel();
      subscription_.reset();
      writing_ = true;
      net::async_write(stream_, http::make_chunk_last(),
                       [self = shared_from_this()](beast::error_code, std::size_t) {
                         self->writing_ = false;
                         self->EndStream();
                       });
      return;
    }
    writing_ = true;
    net::async_write(stream_, http::make_chunk(net::buffer(outbox_.front())),
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       self->writing_ = false;
                       self->outbox_.pop_front();
                       if (ec) {
                         self->closed_ = true;
                         return self->Close();
                       }
                       self->WriteNext();
                     });
  }

  // A stream's peer sends nothing more, so the read that ends tells at once that it went away
  // (the keep-alive write would notice 15-30 s later, holding the socket meanwhile). It also
  // drains the peer after the last chunk (Drain's own read would be a second one).
  void WatchPeer() {
    stream_.async_read_some(net::buffer(peer_watch_),
                            [self = shared_from_this()](beast::error_code ec, std::size_t) {
                              if (ec) {
                                self->closed_ = true;
                                self->ending_ = true;
                                return self->Close();
                              }
                              self->WatchPeer();
                            });
  }

  // After the last chunk: stop sending; the peer's close ends WatchPeer's read, or this timer
  // closes the socket.
  void EndStream() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
    keepalive_.expires_after(std::chrono::seconds(2));
    keepalive_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (!ec) self->Close();
    });
  }

  void ScheduleKeepAlive() {
    keepalive_.expires_after(server_->options.stream_keepalive);
    // The pending wait holds the session: while a stream idles, nothing else does.
    keepalive_.async_wait([self = shared_from_this()](beast::error_code ec) {
      if (ec || self->ending_ || self->closed_) return;
      // A comment line: readers ignore it, and a peer that went away is noticed here.
      self->outbox_.push_back(": keep-alive\n\n");
      self->WriteNext();
      self->ScheduleKeepAlive();
    });
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  HttpServer::Impl* server_;
  bool over_capacity_;
  std::shared_ptr<ConnectionSlot> slot_;
  std::chrono::milliseconds drain_for_{2000};
  std::optional<http::request_parser<http::string_body>> parser_;
  Clock::time_point started_ = Clock::now();
  std::vector<char> drain_;
  std::size_t drained_ = 0;

  net::steady_timer keepalive_;
  net::steady_timer poll_;
  std::vector<char> peer_watch_;
  std::string last_status_;   // of the last state event sent (job streams)
  long last_iteration_ = -1;  // of the last progress event sent (job streams)
  std::shared_ptr<void> subscription_;
  std::optional<http::response<http::empty_body>> sse_response_;
  std::optional<http::response_serializer<http::empty_body>> sse_serializer_;
  std::deque<std::string> outbox_;
  bool writing_ = false;
  bool all_jobs_ = false;
  bool ending_ = false;
  bool closed_ = false;
};

}  // namespace

void HttpServer::Impl::Accept() {
  acceptor.async_accept(
      net::make_strand(ioc), [self = this](beast::error_code ec, tcp::socket socket) {
        if (ec == net::error::operation_aborted || !self->acceptor.is_open()) return;
        if (ec) return self->AcceptAfterPause(ec);
        self->accept_backoff = {};
        // Answers and SSE events are small writes that must go out now, not wait for an ACK.
        beast::error_code ignored;
        socket.set_option(tcp::no_delay(true), ignored);
        const bool over = self->connections.load() >= self->options.max_connections;
        std::make_shared<Session>(std::move(socket), self, over)->Start();
        self->Accept();
      });
}

// EMFILE, ENFILE, ENOBUFS: the pending connection stays in the backlog, so accepting again at
// once fails again at once. Wait (10 ms, doubling to 1 s) for sessions to close, and log at
// most a few lines per window with the count of those held back.
void HttpServer::Impl::AcceptAfterPause(beast::error_code ec) {
  using std::chrono::milliseconds;
  accept_backoff =
      std::clamp<Clock::duration>(accept_backoff * 2, milliseconds(10), milliseconds(1000));
  std::uint64_t suppressed = 0;
  if (accept_log.Allow(&suppressed)) {
    spdlog::warn("accept: {} ({} open connections; pausing {} ms{})", ec.message(),
                 connections.load(),
                 std::chrono::duration_cast<milliseconds>(accept_backoff).count(),
                 suppressed ? "; " + std::to_string(suppressed) + " more not logged" : "");
  }
  if (!accept_pause) accept_pause.emplace(acceptor.get_executor());
  accept_pause->expires_after(accept_backoff);
  accept_pause->async_wait([self = this](beast::error_code wait) {
    if (wait || !self->acceptor.is_open()) return;
    self->Accept();
  });
}

HttpServer::HttpServer(HttpServerOptions options, Router& router, JobEvents& events,
                       Metrics& metrics, DriverHub* drivers)
    : impl_(std::make_unique<Impl>(options, router, events, metrics, drivers)) {}

HttpServer::~HttpServer() { Stop(); }

std::string HttpServer::Listen(const std::string& host, unsigned short port) {
  const std::string where = host + ":" + std::to_string(port);
  beast::error_code ec;
  const auto address = net::ip::make_address(host, ec);
  if (ec) throw std::runtime_error("--listen " + where + ": not an IP address");
  const tcp::endpoint endpoint(address, port);
  auto& acceptor = impl_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("cannot listen on " + where + ": " + ec.message());
  const tcp::endpoint bound = acceptor.local_endpoint();
  impl_->Accept();
  const std::string ip = bound.address().to_string();
  return (bound.address().is_v6() ? "[" + ip + "]" : ip) + ":" + std::to_string(bound.port());
}

void HttpServer::Run(int threads) {
  impl_->work.emplace(impl_->ioc.get_executor());
  for (int i = 0; i < std::max(1, threads); ++i) {
    impl_->threads.emplace_back([impl = impl_.get()] { impl->ioc.run(); });
  }
}

void HttpServer::StopAccepting() {
  net::post(impl_->acceptor.get_executor(), [impl = impl_.get()] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
  });
}

void HttpServer::Stop() {
  if (!impl_) return;
  impl_->work.reset();
  impl_->ioc.stop();
  for (auto& t : impl_->threads) {
    if (t.joinable()) t.join();
  }
  impl_->threads.clear();
}

std::size_t HttpServer::connections() const { return impl_->connections.load(); }

}  // namespace springtune::server
