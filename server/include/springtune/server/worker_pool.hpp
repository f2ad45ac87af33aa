// The pool of solver processes (issue 4). Debian's Ipopt crashes with two solves in one
// process, so every solve runs in a springtune-worker child, one job at a time, fed and read
// over pipes. One slot thread per worker claims the oldest queued job from the store, sends it,
// and turns the worker's lines into store updates and job events (state, per-iteration
// progress). A worker that dies or passes the job's time limit fails only that job, with the
// reason, and is replaced; a cancelled job's worker is told to stop and is killed if it has not
// within `cancel_grace`. While a job runs its slot re-reads it from the store about once a
// second, so that a cancel made through another daemon on a shared store (issue 7) stops the
// solve where it runs, and so does losing the job to another daemon (its lease ran out).
// Slot threads block on pipes and the store, never on I/O threads; a store call that throws
// is logged, never the end of the daemon. An outcome the store fails to record is retried
// (`store_retry_delays`), then recorded as a failure `store_failed` with the store's error; if
// even that fails the slot retries it once a second, so that no job stays `running` once the
// store takes writes again (a full disk that got space back).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "springtune/server/job_events.hpp"
#include "springtune/server/job_store.hpp"
#include "springtune/server/metrics.hpp"
#include "springtune/server/store_health.hpp"
#include "springtune/server/worker_process.hpp"

namespace springtune::server {

struct WorkerPoolOptions {
  std::string worker_binary;  // the springtune-worker executable
  int workers = 2;
  double job_timeout_s = 600.0;      // wall-time cap of any job
  double time_limit_grace_s = 10.0;  // allowed past an optimize task's solver.time_limit
  std::chrono::milliseconds cancel_grace{500};
  std::chrono::milliseconds progress_store_interval{250};  // progress reaches the store this often
  std::chrono::milliseconds store_check_interval{1000};    // a running job is re-read this often
  // Waits before each further attempt to record an outcome the store refused.
  std::vector<std::chrono::milliseconds> store_retry_delays{std::chrono::milliseconds(100),
                                                            std::chrono::milliseconds(300),
                                                            std::chrono::milliseconds(1000)};
};

class WorkerPool {
 public:
  WorkerPool(JobStore& store, JobEvents& events, Metrics& metrics, WorkerPoolOptions options);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Starts every worker. False (and `error` says why) when the worker binary cannot run.
  bool Start(std::string* error);
  // A job was queued: an idle slot claims it now rather than at its next poll.
  void Wake();
  // The store has cancelled job `id`: if it is running here, stop its solve.
  void Cancel(const std::string& id);
  // Stops claiming jobs; running solves get `grace` to finish, then their workers are killed
  // and their jobs go back to the queue. Returns when every slot has stopped.
  void Stop(std::chrono::milliseconds grace);

  int size() const { return static_cast<int>(slots_.size()); }
  int busy() const { return busy_.load(); }
  // Whether the store took the pool's last write.
  const StoreHealth& store_health() const { return store_health_; }

 private:
  struct Slot {
    int index = 0;
    std::thread thread;
    std::string job;  // running job id, guarded by the pool's mutex
    std::atomic<bool> cancel{false};
  };
  void RunSlot(Slot& slot);
  // Runs one claimed job on the slot's worker; resets `worker` when the process had to go.
  void RunJob(Slot& slot, std::unique_ptr<WorkerProcess>& worker, const JobRecord& job);
  // Re-reads the running job; asks the slot to stop it when it was cancelled (through any
  // daemon) or is no longer this daemon's.
  void CheckStillOurs(Slot& slot, const JobRecord& job);
  // Takes a cancel that arrived before the slot knew its job id.
  bool TakeEarlyCancel(const std::string& id);
  // Records a job's outcome, retrying; then its failure `store_failed`; then leaves that to
  // RecordUnrecorded. True when the store took the outcome itself.
  bool RecordOutcome(const std::string& id, JobState state, const std::string& result,
                     const std::string& error, const proto::ResultListFields& list);
  // Another try for each failure RecordOutcome could not record (the store refused writes).
  void RecordUnrecorded();

  JobStore& store_;
  JobEvents& events_;
  Metrics& metrics_;
  WorkerPoolOptions options_;
  std::vector<std::unique_ptr<Slot>> slots_;

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::uint64_t generation_ = 0;           // bumped by Wake
  std::deque<std::string> early_cancels_;  // bounded: cancels no slot was running yet
  bool stopping_ = false;                  // no more claims
  std::atomic<bool> hard_stop_{false};     // kill and requeue what still runs
  std::atomic<int> busy_{0};
  StoreHealth store_health_;
  // Job id -> its `store_failed` error document, not recorded yet; guarded by mutex_.
  std::map<std::string, std::string> unrecorded_;
};

}  // namespace springtune::server
