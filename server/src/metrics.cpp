// The Prometheus exposition (metrics.hpp).
#include "springtune/server/metrics.hpp"

#include <cstdio>
#include <sstream>

namespace springtune::server {

void Metrics::CountRequest(int status) {
  if (status >= 100 && status < static_cast<int>(requests_by_status_.size())) {
    requests_by_status_[static_cast<std::size_t>(status)].fetch_add(1, std::memory_order_relaxed);
  }
}

void Metrics::ObserveSolveSeconds(double seconds) {
  std::size_t bucket = 0;
  while (bucket < kSolveBuckets.size() && seconds > kSolveBuckets[bucket]) ++bucket;
  solve_buckets_[bucket].fetch_add(1, std::memory_order_relaxed);
  solve_count_.fetch_add(1, std::memory_order_relaxed);
  solve_micros_.fetch_add(static_cast<std::uint64_t>(seconds * 1e6), std::memory_order_relaxed);
}

void Metrics::CountWorkerRestart() { worker_restarts_.fetch_add(1, std::memory_order_relaxed); }

std::string Metrics::Render(JobStore& store, int workers, bool store_up) const {
  std::ostringstream out;
  out << "# HELP springtune_jobs Jobs in the store by state.\n# TYPE springtune_jobs gauge\n";
  int queued = 0;
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    const int n = store.Count(s);
    if (s == JobState::kQueued) queued = n;
    out << "springtune_jobs{state=\"" << ToString(s) << "\"} " << n << "\n";
  }
  out << "# HELP springtune_queue_depth Jobs waiting for a worker.\n"
         "# TYPE springtune_queue_depth gauge\nspringtune_queue_depth "
      << queued << "\n";
  out << "# HELP springtune_workers Worker processes in the pool.\n"
         "# TYPE springtune_workers gauge\nspringtune_workers "
      << workers << "\n";
  out << "# HELP springtune_store_up 1 while the job store takes writes, 0 after one failed.\n"
         "# TYPE springtune_store_up gauge\nspringtune_store_up "
      << (store_up ? 1 : 0) << "\n";
  out << "# HELP springtune_solve_seconds Wall time of finished solves in a worker.\n"
         "# TYPE springtune_solve_seconds histogram\n";
  std::uint64_t cumulative = 0;
  char le[32];
  for (std::size_t i = 0; i < kSolveBuckets.size(); ++i) {
    cumulative += solve_buckets_[i].load(std::memory_order_relaxed);
    std::snprintf(le, sizeof le, "%g", kSolveBuckets[i]);
    out << "springtune_solve_seconds_bucket{le=\"" << le << "\"} " << cumulative << "\n";
  }
  cumulative += solve_buckets_.back().load(std::memory_order_relaxed);
  out << "springtune_solve_seconds_bucket{le=\"+Inf\"} " << cumulative << "\n";
  char sum[32];
  std::snprintf(sum, sizeof sum, "%.6f", solve_micros_.load(std::memory_order_relaxed) * 1e-6);
  out << "springtune_solve_seconds_sum " << sum << "\n"
      << "springtune_solve_seconds_count " << solve_count_.load(std::memory_order_relaxed) << "\n";
  out << "# HELP springtune_http_requests_total HTTP requests answered, by status.\n"
         "# TYPE springtune_http_requests_total counter\n";
  for (std::size_t status = 100; status < requests_by_status_.size(); ++status) {
    const std::uint64_t n = requests_by_status_[status].load(std::memory_order_relaxed);
    if (n) out << "springtune_http_requests_total{status=\"" << status << "\"} " << n << "\n";
  }
  out << "# HELP springtune_worker_restarts_total Worker processes replaced (crash, time limit, "
         "cancel not honoured in time).\n"
         "# TYPE springtune_worker_restarts_total counter\nspringtune_worker_restarts_total "
      << worker_restarts_.load(std::memory_order_relaxed) << "\n";
  return out.str();
}

}  // namespace springtune::server
