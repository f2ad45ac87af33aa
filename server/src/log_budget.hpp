// Private to the server: a budget of log lines for a fault that a peer or the system can repeat
// as fast as the daemon can log it (accept failing with EMFILE, malformed WebSocket frames).
// At most `burst` lines per `window`; what is held back is counted and reported with the next
// line let through, so the log stays small but says how often it happened.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>

namespace springtune::server {

class LogBudget {
 public:
  using Clock = std::chrono::steady_clock;
  explicit LogBudget(int burst = 5, Clock::duration window = std::chrono::seconds(10))
      : burst_(burst), window_(window) {}

  // True when a line may be written now; `*suppressed` is then how many were held back since
  // the last line written.
  bool Allow(std::uint64_t* suppressed) {
    std::lock_guard<std::mutex> lock(mutex_);
    const Clock::time_point now = Clock::now();
    if (now - window_start_ >= window_) {
      window_start_ = now;
      used_ = 0;
    }
    if (used_ >= burst_) {
      ++held_;
      return false;
    }
    ++used_;
    *suppressed = held_;
    held_ = 0;
    return true;
  }

 private:
  std::mutex mutex_;
  int burst_;
  Clock::duration window_;
  Clock::time_point window_start_{};
  int used_ = 0;
  std::uint64_t held_ = 0;
};

}  // namespace springtune::server
