// Whether the job store takes writes, as the daemon last found it (issue 18): a store that
// fails to record an outcome (a full disk: "database or disk is full", a database gone) is
// `failing` with the error and since when, until a write succeeds again. /healthz answers 503
// with it, /metrics has a gauge for it. Thread-safe.
#pragma once

#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace springtune::server {

class StoreHealth {
 public:
  struct State {
    bool ok = true;
    std::string error;          // of the last failed write, when failing
    std::int64_t since_ms = 0;  // Unix ms of the first failure in a row
  };

  void Failed(const std::string& error) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_.ok) {
      state_.since_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                            std::chrono::system_clock::now().time_since_epoch())
                            .count();
    }
    state_.ok = false;
    state_.error = error;
  }
  void Succeeded() {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State{};
  }
  State state() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return state_;
  }

 private:
  mutable std::mutex mutex_;
  State state_;
};

}  // namespace springtune::server
