// Many event-stream watchers held open at once (issue 17: 1,000 SSE watchers for 60 s), for
// bench_daemon's part (e). One thread and epoll over plain non-blocking sockets: the client
// library gives a thread per stream, which for a thousand would measure the bench. Each watcher
// sends one GET of an event stream, then reads its answer, splitting it into events by the
// blank line SSE puts after each (text/event-stream: "event: NAME\ndata: JSON\n\n"), and keeps
// the `state` events' data for the bench to check.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/epoll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace springtune::bench {

class SseWatchers {
 public:
  // `count` connections to 127.0.0.1:`port`, each GET `target`. Throws when one cannot connect.
  SseWatchers(int port, const std::string& target, int count) : watchers_(count) {
    rlimit limit{};
    getrlimit(RLIMIT_NOFILE, &limit);
    if (limit.rlim_cur < static_cast<rlim_t>(count) + 64) {
      limit.rlim_cur = std::min<rlim_t>(limit.rlim_max, static_cast<rlim_t>(count) + 256);
      setrlimit(RLIMIT_NOFILE, &limit);
    }
    epoll_ = epoll_create1(0);
    if (epoll_ < 0) throw std::runtime_error(std::string("epoll: ") + std::strerror(errno));
    const std::string request =
        "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nAccept: text/event-stream\r\n\r\n";
    for (int i = 0; i < count; ++i) {
      const int fd = socket(AF_INET, SOCK_STREAM, 0);
      if (fd < 0) throw std::runtime_error(std::string("socket: ") + std::strerror(errno));
      sockaddr_in addr{};
      addr.sin_family = AF_INET;
      addr.sin_port = htons(static_cast<std::uint16_t>(port));
      addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
      if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
          send(fd, request.data(), request.size(), 0) != static_cast<ssize_t>(request.size())) {
        const std::string why = std::strerror(errno);
        close(fd);
        throw std::runtime_error("watcher " + std::to_string(i) + ": " + why);
      }
      fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
      watchers_[i].fd = fd;
      epoll_event ev{};
      ev.events = EPOLLIN;
      ev.data.u32 = static_cast<std::uint32_t>(i);
      epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &ev);
    }
    reader_ = std::thread([this] { Read(); });
  }
  ~SseWatchers() { Close(); }
  SseWatchers(const SseWatchers&) = delete;
  SseWatchers& operator=(const SseWatchers&) = delete;

  // Closes every connection (the daemon should then release its side).
  void Close() {
    if (stop_.exchange(true)) return;
    reader_.join();
    for (Watcher& w : watchers_) {
      if (w.fd >= 0) close(w.fd);
      w.fd = -1;
    }
    close(epoll_);
  }

  int count() const { return static_cast<int>(watchers_.size()); }
  // The data of every `state` event watcher i got so far, in order.
  std::vector<std::string> States(int i) {
    std::lock_guard<std::mutex> lock(mutex_);
    return watchers_[i].states;
  }
  // Watchers whose stream the daemon ended (or refused: not 200).
  int Ended() {
    std::lock_guard<std::mutex> lock(mutex_);
    int n = 0;
    for (const Watcher& w : watchers_) n += w.ended ? 1 : 0;
    return n;
  }
  int Ready() {
    std::lock_guard<std::mutex> lock(mutex_);
    int n = 0;
    for (const Watcher& w : watchers_) n += w.ready ? 1 : 0;
    return n;
  }

 private:
  struct Watcher {
    int fd = -1;
    std::string buffer;
    bool header_done = false;
    bool ready = false;  // its first event came
    bool ended = false;
    std::vector<std::string> states;
  };

  void Read() {
    std::vector<epoll_event> events(256);
    char chunk[16384];
    while (!stop_) {
      const int n = epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), 100);
      for (int e = 0; e < n; ++e) {
        Watcher& w = watchers_[events[e].data.u32];
        while (true) {
          const ssize_t got = recv(w.fd, chunk, sizeof chunk, 0);
          if (got > 0) {
            std::lock_guard<std::mutex> lock(mutex_);
            w.buffer.append(chunk, static_cast<std::size_t>(got));
            Parse(w);
            continue;
          }
          if (got == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
            std::lock_guard<std::mutex> lock(mutex_);
            w.ended = true;
            epoll_ctl(epoll_, EPOLL_CTL_DEL, w.fd, nullptr);
          }
          break;
        }
      }
    }
  }

  // Under mutex_. The header, then events (chunked transfer or not: each chunk-size line
  // is a line without a colon, which SSE ignores, so the events split the same).
  static void Parse(Watcher& w) {
    if (!w.header_done) {
      const std::size_t end = w.buffer.find("\r\n\r\n");
      if (end == std::string::npos) return;
      if (w.buffer.compare(0, 12, "HTTP/1.1 200") != 0) w.ended = true;
      w.buffer.erase(0, end + 4);
      w.header_done = true;
    }
    std::size_t block;
    while ((block = w.buffer.find("\n\n")) != std::string::npos) {
      const std::string text = w.buffer.substr(0, block);
      w.buffer.erase(0, block + 2);
      std::string event, data;
      std::size_t from = 0;
      while (from < text.size()) {
        std::size_t to = text.find('\n', from);
        if (to == std::string::npos) to = text.size();
        std::string line = text.substr(from, to - from);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        if (line.rfind("event: ", 0) == 0) event = line.substr(7);
        if (line.rfind("data: ", 0) == 0) data += line.substr(6);
        from = to + 1;
      }
      if (!event.empty()) w.ready = true;
      if (event == "state") w.states.push_back(data);
    }
  }

  std::vector<Watcher> watchers_;
  int epoll_ = -1;
  std::atomic<bool> stop_{false};
  std::mutex mutex_;
  std::thread reader_;
};

}  // namespace springtune::bench
