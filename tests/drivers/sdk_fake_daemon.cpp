// The fake daemon (sdk_fake_daemon.hpp): one io_context thread; a session per connection reads
// the upgrade request, checks the token, and then reads frames until the connection ends. The
// test's thread only posts to that thread and reads the records under the mutex.
#include "sdk_fake_daemon.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <future>
#include <thread>
#include <utility>

namespace springtune::drivers::testing {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

}  // namespace

class FakeDaemon::Impl {
 public:
  explicit Impl(FakeDaemonOptions options) : options_(std::move(options)) {
    acceptor_.open(tcp::v4());
    acceptor_.set_option(net::socket_base::reuse_address(true));
    acceptor_.bind({net::ip::address_v4::loopback(), 0});
    acceptor_.listen();
    port_ = acceptor_.local_endpoint().port();
    Accept();
    thread_ = std::thread([this] { ioc_.run(); });
  }

  ~Impl() {
    // Cut on the io thread (the sessions are its), then stop it.
    std::promise<void> cut;
    net::post(ioc_, [this, &cut] {
      beast::error_code ignored;
      acceptor_.close(ignored);
      for (const auto& session : sessions_) session->Cut();
      cut.set_value();
    });
    cut.get_future().wait();
    ioc_.stop();
    thread_.join();
  }

  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

  std::optional<Received> WaitFor(const std::function<bool(const Received&)>& match,
                                  std::chrono::milliseconds timeout, std::size_t from,
                                  std::size_t* index) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<Received> found;
    changed_.wait_for(lock, timeout, [&] {
      for (std::size_t i = from; i < received_.size(); ++i) {
        if (match(received_[i])) {
          found = received_[i];
          if (index != nullptr) *index = i;
          return true;
        }
      }
      return false;
    });
    return found;
  }

  bool WaitForConnections(int count, std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    return changed_.wait_for(
        lock, timeout, [&] { return connections_.size() >= static_cast<std::size_t>(count); });
  }

  std::vector<Received> Messages() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return received_;
  }

  std::vector<ConnectionInfo> Connections() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return connections_;
  }

  void SendText(std::string text, bool binary) {
    net::post(ioc_, [this, text = std::move(text), binary]() mutable {
      if (Session* session = Newest()) session->Queue(std::move(text), binary);
    });
  }

  void Drop() {
    net::post(ioc_, [this] {
      if (Session* session = Newest()) session->Cut();
    });
  }

 private:
  class Session : public std::enable_shared_from_this<Session> {
   public:
    Session(Impl& daemon, tcp::socket socket, int index)
        : daemon_(daemon), stream_(std::move(socket)), index_(index) {}

    void Start() {
      http::async_read(
          stream_, buffer_, request_,
          [self = shared_from_this()](beast::error_code ec, std::size_t) { self->OnRequest(ec); });
    }

    void Queue(std::string text, bool binary, bool close_after = false) {
      if (!open_) return;
      outbox_.push_back({std::move(text), binary, close_after});
      Write();
    }

    // TCP close, no close frame.
    void Cut() {
      if (cut_) return;
      cut_ = true;
      open_ = false;
      daemon_.MarkClosed(index_);
      beast::error_code ignored;
      tcp::socket& socket = ws_ ? beast::get_lowest_layer(*ws_).socket() : stream_.socket();
      socket.shutdown(tcp::socket::shutdown_both, ignored);
      socket.close(ignored);
    }

    bool open() const { return open_; }

   private:
    struct Frame {
      std::string text;
      bool binary = false;
      bool close_after = false;
    };

    void OnRequest(beast::error_code ec) {
      if (ec) return daemon_.MarkClosed(index_);
      const std::string authorization(request_[http::field::authorization]);
      const bool authorized = authorization == "Bearer " + daemon_.options_.token;
      daemon_.SetUpgrade(index_, authorization, authorized ? 101 : 401);
      if (!websocket::is_upgrade(request_) || !authorized) {
        response_.result(http::status::unauthorized);
        response_.version(request_.version());
        response_.set(http::field::content_type, "application/json");
        response_.body() = R"({"error":{"code":"unauthorized","message":"no valid token"}})";
        response_.keep_alive(false);
        response_.prepare_payload();
        http::async_write(
            stream_, response_,
            [self = shared_from_this()](beast::error_code, std::size_t) { self->Cut(); });
        return;
      }
      ws_.emplace(std::move(stream_));
      ws_->async_accept(request_, [self = shared_from_this()](beast::error_code accept_ec) {
        if (accept_ec) return self->daemon_.MarkClosed(self->index_);
        self->open_ = true;
        self->Read();
      });
    }

    void Read() {
      ws_->async_read(frame_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
        self->OnRead(ec);
      });
    }

    void OnRead(beast::error_code ec) {
      if (ec) {
        open_ = false;
        return daemon_.MarkClosed(index_);
      }
      std::string text = beast::buffers_to_string(frame_.data());
      frame_.consume(frame_.size());
      const bool hello = daemon_.Record(index_, text);
      if (hello) OnHello();
      if (open_) Read();
    }

    void OnHello() {
      const FakeDaemonOptions& options = daemon_.options_;
      if (index_ < options.drop_on_hello) return Cut();
      if (options.reject) {
        return Queue(proto::driver::Serialize(proto::driver::DaemonMessage{*options.reject}), false,
                     true);
      }
      proto::driver::Welcome welcome;
      welcome.heartbeat_s = options.heartbeat_s;
      welcome.protocol = options.welcome_protocol;
      Queue(proto::driver::Serialize(proto::driver::DaemonMessage{welcome}), false);
    }

    void Write() {
      if (writing_ || outbox_.empty() || !open_) return;
      writing_ = true;
      ws_->text(!outbox_.front().binary);
      ws_->async_write(net::buffer(outbox_.front().text),
                       [self = shared_from_this()](beast::error_code ec, std::size_t) {
                         self->writing_ = false;
                         const bool close_after = self->outbox_.front().close_after;
                         self->outbox_.pop_front();
                         if (ec) return self->Cut();
                         if (close_after) {
                           self->ws_->async_close(websocket::close_code::normal,
                                                  [self](beast::error_code) { self->Cut(); });
                           return;
                         }
                         self->Write();
                       });
    }

    Impl& daemon_;
    beast::tcp_stream stream_;
    std::optional<websocket::stream<beast::tcp_stream>> ws_;
    beast::flat_buffer buffer_;
    beast::flat_buffer frame_;
    http::request<http::string_body> request_;
    http::response<http::string_body> response_;
    std::deque<Frame> outbox_;
    bool writing_ = false;
    bool open_ = false;
    bool cut_ = false;
    int index_;
  };

  void Accept() {
    acceptor_.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (ec) return;
      int index = 0;
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        index = static_cast<int>(connections_.size());
        ConnectionInfo info;
        info.accepted = Clock::now();
        connections_.push_back(info);
      }
      changed_.notify_all();
      auto session = std::make_shared<Session>(*this, std::move(socket), index);
      sessions_.push_back(session);
      session->Start();
      Accept();
    });
  }

  Session* Newest() {
    for (auto it = sessions_.rbegin(); it != sessions_.rend(); ++it) {
      if ((*it)->open()) return it->get();
    }
    return nullptr;
  }

  // True for a hello.
  bool Record(int connection, const std::string& text) {
    Received r;
    r.connection = connection;
    r.at = Clock::now();
    r.text = text;
    proto::driver::Parsed<proto::driver::DriverMessage> parsed =
        proto::driver::ParseDriverMessage(text);
    if (parsed.ok()) {
      r.message = std::move(parsed.message);
    } else if (parsed.error) {
      r.error = parsed.error->message;
    }
    const bool hello = r.As<proto::driver::Hello>() != nullptr;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      received_.push_back(std::move(r));
    }
    changed_.notify_all();
    return hello;
  }

  void SetUpgrade(int connection, const std::string& authorization, int status) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      connections_[static_cast<std::size_t>(connection)].authorization = authorization;
      connections_[static_cast<std::size_t>(connection)].status = status;
    }
    changed_.notify_all();
  }

  void MarkClosed(int connection) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      auto& info = connections_[static_cast<std::size_t>(connection)];
      if (!info.closed) info.closed = Clock::now();
    }
    changed_.notify_all();
  }

  FakeDaemonOptions options_;
  net::io_context ioc_{1};
  tcp::acceptor acceptor_{ioc_};
  unsigned short port_ = 0;
  std::vector<std::shared_ptr<Session>> sessions_;  // the io thread's
  std::thread thread_;

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<Received> received_;
  std::vector<ConnectionInfo> connections_;
};

FakeDaemon::FakeDaemon(FakeDaemonOptions options)
    : impl_(std::make_unique<Impl>(std::move(options))) {}

FakeDaemon::~FakeDaemon() = default;

std::string FakeDaemon::url() const { return impl_->url(); }

std::optional<Received> FakeDaemon::WaitFor(const std::function<bool(const Received&)>& match,
                                            std::chrono::milliseconds timeout, std::size_t from,
                                            std::size_t* index) {
  return impl_->WaitFor(match, timeout, from, index);
}

bool FakeDaemon::WaitForConnections(int count, std::chrono::milliseconds timeout) {
  return impl_->WaitForConnections(count, timeout);
}

std::vector<Received> FakeDaemon::Messages() const { return impl_->Messages(); }

std::vector<ConnectionInfo> FakeDaemon::Connections() const { return impl_->Connections(); }

void FakeDaemon::Send(const proto::driver::DaemonMessage& message) {
  impl_->SendText(proto::driver::Serialize(message), false);
}

void FakeDaemon::SendText(const std::string& text, bool binary) { impl_->SendText(text, binary); }

void FakeDaemon::Drop() { impl_->Drop(); }

}  // namespace springtune::drivers::testing
