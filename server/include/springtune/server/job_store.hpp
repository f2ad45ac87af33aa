// The daemon's durable job queue (issue 4): tasks, their states
//   queued → running → succeeded | failed | cancelled,
// progress, results, errors and timestamps. An interface, so that the embedded SQLite store
// of one daemon and a shared PostgreSQL store of several (issue 7) are interchangeable; every
// call that changes a job is durable when it returns, so the daemon may answer 202 right after
// Submit and nothing it accepted is lost to a crash. Documents are kept as JSON text: the store
// neither parses nor validates them (proto/ does, before Submit); what the job list shows of
// them comes in beside them, read out by proto (list_fields.hpp).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "springtune/proto/list_fields.hpp"

namespace springtune::server {

enum class JobState { kQueued, kRunning, kSucceeded, kFailed, kCancelled };

// What a store throws when it cannot do a call (a full disk, a database that is gone or refuses
// the statement), its message naming the job store and the cause. The router answers it 503
// `store_failing`, as /healthz reports it: the daemon is sound, its store is not. Bad arguments
// stay std::invalid_argument.
class StoreFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* ToString(JobState state);
std::optional<JobState> JobStateFromString(const std::string& text);
bool IsFinal(JobState state);

struct JobRecord {
  std::string id;
  JobState state = JobState::kQueued;
  std::string task;              // the task document (JSON text)
  std::string progress;          // JSON text, "{}" until a worker reports
  std::string result;            // JSON text when succeeded, else empty
  std::string error;             // JSON error document when failed, else empty
  std::string idempotency_key;   // empty when the client gave none
  int attempts = 0;              // times a worker has taken it
  std::int64_t created_ms = 0;   // Unix time in ms
  std::int64_t started_ms = 0;   // 0 until taken
  std::int64_t finished_ms = 0;  // 0 until final
};

// A line of the job list: the record's state and times, and the few members of its documents
// that a list shows (the dashboard's, GET /v1/jobs): the list fields given to Submit and
// Finish, so that a page of 50 jobs neither carries nor parses 50 results.
struct JobSummary {
  std::string id;
  JobState state = JobState::kQueued;
  int attempts = 0;
  std::int64_t created_ms = 0;
  std::int64_t started_ms = 0;
  std::int64_t finished_ms = 0;
  std::string name;                        // the task's name; empty when it has none
  std::string index;                       // "J1", "J2" or "JT"
  std::string actuator;                    // "sea" or "pea"
  std::string trajectory;                  // "fourier", "samples" or "optimize"
  std::optional<double> savings_vs_rigid;  // of the result, once succeeded
  std::string stiffness;  // the result's stiffness array as JSON text, once succeeded
};

// A succeeded job's run on an arm (issue 5): dispatched → running → completed, or refused by
// the driver, or aborted (the driver went away, or the daemon restarted during the run).
enum class ExecutionState { kDispatched, kRunning, kCompleted, kRefused, kAborted };
const char* ToString(ExecutionState state);
bool IsFinal(ExecutionState state);

struct ExecutionRecord {
  std::string id;
  std::string job;
  std::string driver;
  ExecutionState state = ExecutionState::kDispatched;
  int cycles = 0;
  std::string reason;  // why it was refused or aborted
  std::string report;  // JSON text once completed, else empty
  std::int64_t telemetry_samples = 0;
  std::int64_t created_ms = 0;
  std::int64_t finished_ms = 0;
};

struct SubmitOutcome {
  JobRecord job;
  bool existed = false;  // the idempotency key named a job submitted before: that one came back
};

class JobStore {
 public:
  virtual ~JobStore() = default;

  // Stores a new queued job, or returns the job an earlier Submit stored with the same
  // non-empty idempotency key.
  virtual SubmitOutcome Submit(const std::string& task, const std::string& idempotency_key,
                               const proto::TaskListFields& list) = 0;
  virtual std::optional<JobRecord> Get(const std::string& id) = 0;
  // The job an earlier Submit stored with this non-empty idempotency key, if any.
  virtual std::optional<JobRecord> FindByIdempotencyKey(const std::string& key) = 0;
  // Newest first; `limit` jobs created before the job `before` (all when empty).
  virtual std::vector<JobSummary> List(int limit, const std::string& before) = 0;
  // The oldest queued job, now running with one more attempt; nothing when the queue is empty.
  virtual std::optional<JobRecord> ClaimNext() = 0;
  virtual bool UpdateProgress(const std::string& id, const std::string& progress) = 0;
  // running → succeeded (result, and its list fields) or failed (error; `list` empty). False
  // when the job is not running (for example cancelled meanwhile): the outcome is then dropped.
  virtual bool Finish(const std::string& id, JobState state, const std::string& result,
                      const std::string& error, const proto::ResultListFields& list) = 0;
  // queued or running → cancelled; false when the job is unknown or already final.
  virtual bool Cancel(const std::string& id) = 0;
  // running → queued, the attempt not counted: for a solve the daemon itself stopped (SIGTERM
  // past its grace period). False when the job is not running.
  virtual bool Requeue(const std::string& id) = 0;
  // After a restart: jobs left running go back to the queue, or fail with reason
  // "interrupted" once they have been taken max_attempts times. Returns how many were requeued.
  virtual int RecoverInterrupted(int max_attempts) = 0;
  virtual int Count(JobState state) = 0;

  // Executions (issue 5).
  virtual ExecutionRecord CreateExecution(const std::string& job, const std::string& driver,
                                          int cycles) = 0;
  virtual std::optional<ExecutionRecord> GetExecution(const std::string& id) = 0;
  // The executions of a job, oldest first.
  virtual std::vector<ExecutionRecord> ExecutionsOf(const std::string& job) = 0;
  // Moves a non-final execution to `state`; false when it is unknown or final already.
  virtual bool UpdateExecution(const std::string& id, ExecutionState state,
                               const std::string& reason, const std::string& report) = 0;
  // Stores one telemetry batch (JSON text) of `samples` samples, unless the execution holds
  // max_samples already; false then (or when it is unknown).
  virtual bool AppendTelemetry(const std::string& id, const std::string& batch,
                               std::int64_t samples, std::int64_t max_samples) = 0;
  // The stored batches, in order.
  virtual std::vector<std::string> Telemetry(const std::string& id) = 0;
  // After a restart no driver is connected: every unfinished execution is aborted.
  virtual int AbortUnfinishedExecutions(const std::string& reason) = 0;
};

// The embedded store: one SQLite file in WAL mode with synchronous=FULL, so a commit survives
// a power cut as well as a kill -9. Safe to call from several threads (one connection behind a
// mutex). Throws StoreFailure when the file cannot be opened or created, or a call fails.
std::unique_ptr<JobStore> OpenSqliteJobStore(const std::string& path);

// The shared store of several daemons (issue 7): one PostgreSQL database whose queue every
// daemon claims from. A running job is held by a lease: the store instance that claimed it
// renews it from a background thread every lease/3 while the instance lives; a daemon that
// dies (or loses the database) for longer than `lease` has its jobs taken by another.
struct PostgresStoreOptions {
  // A libpq connection URL (postgres://USER[:PASSWORD]@HOST[:PORT]/DB?...) or key=value string.
  std::string conninfo;
  std::chrono::milliseconds lease{10'000};
  // Claims of a job whose lease expired count as attempts; past this many it fails instead.
  int max_attempts = 3;
  // This instance's identity in the leases; empty (the default): 128 random bits. Two live
  // instances must never share one, so set it only to play a dead instance in tests.
  std::string owner;
  // At most this many connections serve the calls (opened as concurrent calls need them), plus
  // one of the lease thread's. The daemon gives one per thread that calls the store.
  int connections = 4;
};

// Opens (and creates, under an advisory lock, when missing) the schema. Throws
// std::invalid_argument on bad options and StoreFailure with the server's message when the
// database cannot be reached (or, later, a call fails). How it differs from the SQLite store, call
// by call:
// - Timestamps come from the PostgreSQL server's clock: one clock for daemons on several hosts.
// - ClaimNext also takes a running job whose lease expired (attempts + 1); one that had
//   max_attempts attempts fails with code "interrupted" instead, as RecoverInterrupted does.
// - UpdateProgress, Finish and Requeue act only on jobs this instance holds the lease of (false
//   otherwise): a daemon presumed dead cannot overwrite the outcome of the one that took over.
// - RecoverInterrupted requeues only jobs whose lease expired (and this instance's leftovers),
//   never the running jobs of a live daemon; AbortUnfinishedExecutions likewise aborts only
//   this instance's executions and those of daemons whose heartbeat stopped (the lease thread
//   also aborts the latter as it notices them).
// - Reads (Get, List, Count, ...) are retried once on a fresh connection when it broke, and so
//   are Submit, UpdateProgress and Finish, made safe to send twice; any other write whose fate
//   is unknown is not resent: it throws, and the next call on that connection reconnects.
std::unique_ptr<JobStore> OpenPostgresJobStore(const PostgresStoreOptions& options);

// The connection string with any password replaced by "***", for logs and error messages.
std::string RedactedConninfo(const std::string& conninfo);

}  // namespace springtune::server
