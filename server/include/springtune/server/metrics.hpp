// The daemon's counters for GET /metrics, rendered in the Prometheus text format (0.0.4):
// HTTP requests by status, the solve-time histogram and worker restarts are counted here
// (lock-free on the request path); jobs by state and the queue depth are read from the store
// when scraped, so they are right after a restart too.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "springtune/server/job_store.hpp"

namespace springtune::server {

class Metrics {
 public:
  void CountRequest(int status);
  void ObserveSolveSeconds(double seconds);
  void CountWorkerRestart();

  // The whole exposition; `workers` is the pool's size.
  // `store_up`: whether the store took the daemon's last write (StoreHealth).
  std::string Render(JobStore& store, int workers, bool store_up = true) const;

  // Upper bounds of the solve-time buckets, in seconds (+Inf is implied).
  static constexpr std::array<double, 14> kSolveBuckets = {
      0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 300};

 private:
  std::array<std::atomic<std::uint64_t>, 600> requests_by_status_{};
  std::array<std::atomic<std::uint64_t>, kSolveBuckets.size() + 1> solve_buckets_{};
  std::atomic<std::uint64_t> solve_count_{0};
  std::atomic<std::uint64_t> solve_micros_{0};
  std::atomic<std::uint64_t> worker_restarts_{0};
};

}  // namespace springtune::server
