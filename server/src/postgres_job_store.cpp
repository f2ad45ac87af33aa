// The shared PostgreSQL job store of several daemons (job_store.hpp, issue 7). The schema
// mirrors the SQLite store's, plus a lease on every running job (lease_owner, lease_expires_ms),
// an owner on every execution and a `daemons` table of heartbeats. Choices, and why:
// - A claim is one UPDATE over a `FOR UPDATE SKIP LOCKED` pick: concurrent claimers never wait
//   on each other nor take the same row, and the claim needs no transaction of ours.
// - Leases are renewed only for the jobs this instance handed out and has not finished (held_):
//   a job whose Finish failed (the database went away meanwhile) is then not held forever, its
//   lease runs out and another daemon solves it again.
// - Times are the server's (statement_timestamp): daemons on several hosts share one clock.
// - Documents are text, not jsonb, so that what a worker wrote comes back byte for byte; the
//   list casts them with a guard function that turns text that is not JSON into NULL.
// - Every value travels as a parameter of PQexecParams; SQL text is constant.
// - A small pool of connections (ConnectionPool, up to PostgresStoreOptions::connections,
//   opened as calls need them) serves the calls, one call per connection at a time, so that a
//   read never queues behind another thread's write; the lease thread has one of its own, so
//   that a long call never delays a renewal. A connection found broken is reset (reconnected)
//   before its next statement: a restart of the server costs each connection one failure.
// - A statement that broke with its connection is run again when that is safe: reads, the
//   progress (the same value twice), a submit (its id is chosen before the first try, so a
//   second INSERT finds the first) and a finish (its second form takes a row that already holds
//   this very outcome as recorded). A claim, a cancel or a requeue is not resent: it throws,
//   the caller tries again later (a claim that did commit runs out its lease and is taken anew).
// - Executions carry their daemon's owner id and `daemons` holds each live instance's heartbeat
//   (renewed with its leases): a daemon starting up, or the lease thread, aborts only the
//   executions of daemons that stopped, never those whose driver is still connected elsewhere.
// The small libpq wrapper (Rows, Connection) lives here while this is its only user.
#include <libpq-fe.h>

#include <algorithm>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "random_id.hpp"
#include "springtune/server/job_store.hpp"

namespace springtune::server {
namespace {

#define ST_NOW "(extract(epoch from statement_timestamp()) * 1000)::bigint"

constexpr const char* kSchema =
    "SELECT pg_advisory_xact_lock(7365727665);"  // one daemon creates, the others wait
    "CREATE TABLE IF NOT EXISTS jobs (seq BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
    " id TEXT NOT NULL UNIQUE, state TEXT NOT NULL, task TEXT NOT NULL,"
    " progress TEXT NOT NULL DEFAULT '{}', result TEXT NOT NULL DEFAULT '',"
    " error TEXT NOT NULL DEFAULT '', idempotency_key TEXT NOT NULL DEFAULT '',"
    " attempts INTEGER NOT NULL DEFAULT 0, created_ms BIGINT NOT NULL,"
    " started_ms BIGINT NOT NULL DEFAULT 0, finished_ms BIGINT NOT NULL DEFAULT 0,"
    " lease_owner TEXT NOT NULL DEFAULT '', lease_expires_ms BIGINT NOT NULL DEFAULT 0);"
    "CREATE UNIQUE INDEX IF NOT EXISTS jobs_idempotency ON jobs(idempotency_key)"
    " WHERE idempotency_key <> '';"
    "CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, seq);"
    "CREATE INDEX IF NOT EXISTS jobs_active ON jobs(seq) WHERE state IN ('queued', 'running');"
    "CREATE TABLE IF NOT EXISTS executions (seq BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
    " id TEXT NOT NULL UNIQUE, job TEXT NOT NULL, driver TEXT NOT NULL, state TEXT NOT NULL,"
    " cycles INTEGER NOT NULL, reason TEXT NOT NULL DEFAULT '', report TEXT NOT NULL DEFAULT '',"
    " telemetry_samples BIGINT NOT NULL DEFAULT 0, created_ms BIGINT NOT NULL,"
    " finished_ms BIGINT NOT NULL DEFAULT 0, owner TEXT NOT NULL DEFAULT '');"
    "CREATE INDEX IF NOT EXISTS executions_job ON executions(job, seq);"
    "CREATE INDEX IF NOT EXISTS executions_open ON executions(owner)"
    " WHERE state IN ('dispatched', 'running');"
    "CREATE TABLE IF NOT EXISTS telemetry (seq BIGINT GENERATED ALWAYS AS IDENTITY PRIMARY KEY,"
    " execution TEXT NOT NULL, batch TEXT NOT NULL);"
    "CREATE INDEX IF NOT EXISTS telemetry_execution ON telemetry(execution, seq);"
    "CREATE TABLE IF NOT EXISTS daemons (owner TEXT PRIMARY KEY, expires_ms BIGINT NOT NULL);"
    "CREATE OR REPLACE FUNCTION springtune_try_jsonb(doc text) RETURNS jsonb"
    " LANGUAGE plpgsql IMMUTABLE AS $$ BEGIN RETURN doc::jsonb;"
    " EXCEPTION WHEN others THEN RETURN NULL; END $$;";

constexpr const char* kColumns =
    " id, state, task, progress, result, error, idempotency_key, attempts, created_ms,"
    " started_ms, finished_ms ";
constexpr const char* kExecutionColumns =
    " id, job, driver, state, cycles, reason, report, telemetry_samples, created_ms,"
    " finished_ms ";
constexpr const char* kInterrupted =
    R"({"error": {"code": "interrupted", "message": "the daemon running this job stopped )"
    R"(too many times"}})";
// An execution of another daemon, whose heartbeat stopped.
#define ST_ORPHANED                                     \
  "owner <> $1 AND NOT EXISTS (SELECT 1 FROM daemons d" \
  " WHERE d.owner = executions.owner AND d.expires_ms >= " ST_NOW ")"

using detail::NewId;

std::string StoreError(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return "job store: " + text;
}

// A query's rows, cleared on scope exit.
class Rows {
 public:
  explicit Rows(PGresult* r) : r_(r) {}
  ~Rows() { PQclear(r_); }
  Rows(Rows&& o) noexcept : r_(o.r_) { o.r_ = nullptr; }
  Rows(const Rows&) = delete;
  Rows& operator=(const Rows&) = delete;
  Rows& operator=(Rows&&) = delete;

  int size() const { return PQntuples(r_); }
  int changed() const { return std::atoi(PQcmdTuples(r_)); }
  std::string Text(int row, int col) const { return PQgetvalue(r_, row, col); }
  std::int64_t Int(int row, int col) const {
    return PQgetisnull(r_, row, col) ? 0 : std::strtoll(PQgetvalue(r_, row, col), nullptr, 10);
  }
  std::optional<double> Double(int row, int col) const {
    if (PQgetisnull(r_, row, col)) return std::nullopt;
    return std::strtod(PQgetvalue(r_, row, col), nullptr);
  }

 private:
  PGresult* r_;
};

// One libpq connection; not thread-safe (the pool hands it to one caller at a time).
class Connection {
 public:
  explicit Connection(const std::string& conninfo) {
    // Defaults first: with expand_dbname the URL's own settings override them.
    const char* keys[] = {"connect_timeout", "application_name", "dbname", nullptr};
    const char* values[] = {"10", "springtuned", conninfo.c_str(), nullptr};
    conn_ = PQconnectdbParams(keys, values, 1);
    if (conn_ == nullptr) throw StoreFailure("job store: out of memory");
    if (PQstatus(conn_) != CONNECTION_OK) {
      const std::string why = StoreError(PQerrorMessage(conn_));
      PQfinish(conn_);
      throw StoreFailure(why);
    }
    // The server's notices ("relation exists, skipping") are not for the daemon's stderr.
    PQsetNoticeProcessor(
        conn_, [](void*, const char*) {}, nullptr);
  }
  ~Connection() { PQfinish(conn_); }
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  // Runs one statement; `retry` when running it twice does no harm (reads).
  Rows Exec(const char* sql, const std::vector<std::string>& params, bool retry = false) {
    std::vector<const char*> values;
    values.reserve(params.size());
    for (const std::string& p : params) values.push_back(p.c_str());
    for (int attempt = 0;; ++attempt) {
      if (PQstatus(conn_) != CONNECTION_OK) PQreset(conn_);
      if (PQstatus(conn_) != CONNECTION_OK) throw StoreFailure(StoreError(PQerrorMessage(conn_)));
      PGresult* r = PQexecParams(conn_, sql, static_cast<int>(values.size()), nullptr,
                                 values.data(), nullptr, nullptr, 0);
      const ExecStatusType status = PQresultStatus(r);
      if (status == PGRES_COMMAND_OK || status == PGRES_TUPLES_OK) return Rows(r);
      const std::string why = StoreError(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_));
      PQclear(r);
      if (!(retry && attempt == 0 && PQstatus(conn_) == CONNECTION_BAD)) {
        throw StoreFailure(why);
      }
    }
  }
  // The connection broke (the server went away): the next Exec reconnects first.
  bool broken() const { return PQstatus(conn_) == CONNECTION_BAD; }
  void Script(const char* sql) {
    PGresult* r = PQexec(conn_, sql);
    const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK;
    const std::string why =
        ok ? "" : StoreError(r ? PQresultErrorMessage(r) : PQerrorMessage(conn_));
    PQclear(r);
    if (!ok) throw StoreFailure(why);
  }

 private:
  PGconn* conn_ = nullptr;
};

// Up to `size` connections, opened on demand, each handed to one caller at a time. libpq has
// no pool of its own; a mutex, a condition variable and a free list are all this needs.
class ConnectionPool {
 public:
  ConnectionPool(std::string conninfo, int size) : conninfo_(std::move(conninfo)), size_(size) {
    free_.push_back(std::make_unique<Connection>(conninfo_));  // fails now if unreachable
    opened_ = 1;
  }

  // A connection taken from the pool, given back on scope exit.
  class PooledConnection {
   public:
    PooledConnection(ConnectionPool& pool, std::unique_ptr<Connection> c)
        : pool_(pool), c_(std::move(c)) {}
    ~PooledConnection() { pool_.GiveBack(std::move(c_)); }
    PooledConnection(const PooledConnection&) = delete;
    PooledConnection& operator=(const PooledConnection&) = delete;
    PooledConnection(PooledConnection&&) = delete;
    PooledConnection& operator=(PooledConnection&&) = delete;
    Connection& operator*() const { return *c_; }
    Connection* operator->() const { return c_.get(); }

   private:
    ConnectionPool& pool_;
    std::unique_ptr<Connection> c_;
  };

  PooledConnection Acquire() {
    std::unique_lock<std::mutex> lock(mutex_);
    given_back_.wait(lock, [this] { return !free_.empty() || opened_ < size_; });
    if (!free_.empty()) {
      std::unique_ptr<Connection> c = std::move(free_.back());
      free_.pop_back();
      return PooledConnection(*this, std::move(c));
    }
    ++opened_;
    lock.unlock();
    try {
      return PooledConnection(*this, std::make_unique<Connection>(conninfo_));
    } catch (...) {
      lock.lock();
      --opened_;
      given_back_.notify_one();
      throw;
    }
  }

 private:
  void GiveBack(std::unique_ptr<Connection> c) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      free_.push_back(std::move(c));
    }
    given_back_.notify_one();
  }

  const std::string conninfo_;
  const int size_;
  std::mutex mutex_;  // guards free_ and opened_
  std::condition_variable given_back_;
  std::vector<std::unique_ptr<Connection>> free_;
  int opened_ = 0;
};

// Runs `call(connection)` on a pooled connection, and once more when the connection broke
// under it: only for calls that are safe to run twice (see the file's comment).
template <typename Call>
auto Resending(ConnectionPool& pool, Call&& call) {
  auto db = pool.Acquire();
  try {
    return call(*db, false);
  } catch (const std::exception&) {
    if (!db->broken()) throw;
  }
  return call(*db, true);  // Exec reconnects first
}

JobRecord ReadRecord(const Rows& s, int row) {
  JobRecord r;
  r.id = s.Text(row, 0);
  r.state = JobStateFromString(s.Text(row, 1)).value_or(JobState::kFailed);
  r.task = s.Text(row, 2);
  r.progress = s.Text(row, 3);
  r.result = s.Text(row, 4);
  r.error = s.Text(row, 5);
  r.idempotency_key = s.Text(row, 6);
  r.attempts = static_cast<int>(s.Int(row, 7));
  r.created_ms = s.Int(row, 8);
  r.started_ms = s.Int(row, 9);
  r.finished_ms = s.Int(row, 10);
  return r;
}

ExecutionRecord ReadExecution(const Rows& s, int row) {
  ExecutionRecord e;
  e.id = s.Text(row, 0);
  e.job = s.Text(row, 1);
  e.driver = s.Text(row, 2);
  e.state = ExecutionState::kAborted;
  for (ExecutionState st :
       {ExecutionState::kDispatched, ExecutionState::kRunning, ExecutionState::kCompleted,
        ExecutionState::kRefused, ExecutionState::kAborted}) {
    if (s.Text(row, 3) == ToString(st)) e.state = st;
  }
  e.cycles = static_cast<int>(s.Int(row, 4));
  e.reason = s.Text(row, 5);
  e.report = s.Text(row, 6);
  e.telemetry_samples = s.Int(row, 7);
  e.created_ms = s.Int(row, 8);
  e.finished_ms = s.Int(row, 9);
  return e;
}

std::string Sql(const char* a, const char* b, const char* c = "") { return std::string(a) + b + c; }

class PostgresJobStore : public JobStore {
 public:
  explicit PostgresJobStore(const PostgresStoreOptions& o)
      : options_(o),
        owner_(o.owner.empty() ? NewId() : o.owner),
        lease_ms_(std::to_string(o.lease.count())),
        pool_(o.conninfo, std::max(o.connections, 1)),
        renewer_db_(o.conninfo) {
    auto db = pool_.Acquire();
    db->Script(kSchema);
    Heartbeat(*db);
    renewer_ = std::thread([this] { RenewLeases(); });
  }

  ~PostgresJobStore() override {
    {
      std::lock_guard<std::mutex> lock(renew_mutex_);
      stop_ = true;
    }
    renew_wake_.notify_all();
    renewer_.join();
    // Gone cleanly: the other daemons may abort this one's executions at once. Its jobs keep
    // their leases until they expire (a clean daemon has requeued or finished them already).
    try {
      pool_.Acquire()->Exec("DELETE FROM daemons WHERE owner = $1", {owner_});
    } catch (const std::exception&) {
    }
  }
  PostgresJobStore(const PostgresJobStore&) = delete;
  PostgresJobStore& operator=(const PostgresJobStore&) = delete;

  // The list fields are read from the stored documents by List (jsonb), not kept as columns.
  SubmitOutcome Submit(const std::string& task, const std::string& key,
                       const proto::TaskListFields& /*list*/) override {
    // The id is chosen once: an INSERT sent again finds the row of the first when it committed.
    const std::string id = NewId();
    return Resending(pool_, [&](Connection& db, bool) {
      SubmitOutcome out;
      const Rows made =
          db.Exec(Sql("INSERT INTO jobs (id, state, task, idempotency_key, created_ms)"
                      " VALUES ($1, 'queued', $2, $3, " ST_NOW ") ON CONFLICT DO NOTHING RETURNING",
                      kColumns)
                      .c_str(),
                  {id, task, key});
      if (made.size() == 1) {
        out.job = ReadRecord(made, 0);
        return out;
      }
      const Rows old = db.Exec(Sql("SELECT", kColumns,
                                   "FROM jobs WHERE id = $1 OR (idempotency_key <> ''"
                                   " AND idempotency_key = $2) ORDER BY id = $1 DESC LIMIT 1")
                                   .c_str(),
                               {id, key});
      if (old.size() != 1) throw StoreFailure("job store: idempotency key lost: " + key);
      out.job = ReadRecord(old, 0);
      out.existed = out.job.id != id;
      return out;
    });
  }

  std::optional<JobRecord> FindByIdempotencyKey(const std::string& key) override {
    if (key.empty()) return std::nullopt;
    const Rows s = pool_.Acquire()->Exec(
        Sql("SELECT", kColumns, "FROM jobs WHERE idempotency_key = $1").c_str(), {key}, true);
    if (s.size() == 0) return std::nullopt;
    return ReadRecord(s, 0);
  }

  std::optional<JobRecord> Get(const std::string& id) override {
    const Rows s = pool_.Acquire()->Exec(Sql("SELECT", kColumns, "FROM jobs WHERE id = $1").c_str(),
                                         {id}, true);
    if (s.size() == 0) return std::nullopt;
    return ReadRecord(s, 0);
  }

  std::vector<JobSummary> List(int limit, const std::string& before) override {
    // Only the page's rows are cast (the inner query); `t` and `r` are NULL when not JSON.
    const char* sql =
        "SELECT id, state, attempts, created_ms, started_ms, finished_ms, t ->> 'name',"
        " t ->> 'index', t -> 'actuator' ->> 'type',"
        " CASE WHEN t -> 'trajectory' -> 'optimize' IS NOT NULL THEN 'optimize'"
        "   WHEN t -> 'trajectory' -> 'samples' IS NOT NULL THEN 'samples'"
        "   WHEN t -> 'trajectory' -> 'fourier' IS NOT NULL THEN 'fourier' END,"
        " CASE WHEN jsonb_typeof(r -> 'savings_vs_rigid') = 'number'"
        "   THEN (r ->> 'savings_vs_rigid')::float8 END,"
        " (r -> 'stiffness')::text"
        " FROM (SELECT *, springtune_try_jsonb(task) AS t,"
        "   springtune_try_jsonb(NULLIF(result, '')) AS r FROM jobs"
        "   WHERE $2 = '' OR seq < (SELECT seq FROM jobs WHERE id = $2)"
        "   ORDER BY seq DESC LIMIT $1) page ORDER BY seq DESC";
    const Rows s = pool_.Acquire()->Exec(sql, {std::to_string(limit), before}, true);
    std::vector<JobSummary> out;
    out.reserve(static_cast<std::size_t>(s.size()));
    for (int i = 0; i < s.size(); ++i) {
      JobSummary j;
      j.id = s.Text(i, 0);
      j.state = JobStateFromString(s.Text(i, 1)).value_or(JobState::kFailed);
      j.attempts = static_cast<int>(s.Int(i, 2));
      j.created_ms = s.Int(i, 3);
      j.started_ms = s.Int(i, 4);
      j.finished_ms = s.Int(i, 5);
      j.name = s.Text(i, 6);
      j.index = s.Text(i, 7);
      j.actuator = s.Text(i, 8);
      j.trajectory = s.Text(i, 9);
      j.savings_vs_rigid = s.Double(i, 10);
      j.stiffness = s.Text(i, 11);
      out.push_back(std::move(j));
    }
    return out;
  }

  std::optional<JobRecord> ClaimNext() override {
    const std::string max = std::to_string(options_.max_attempts);
    auto db = pool_.Acquire();
    FailWornOut(*db, max);
    const Rows s = db->Exec(
        Sql("UPDATE jobs SET state = 'running', attempts = attempts + 1, started_ms = " ST_NOW
            ", lease_owner = $1, lease_expires_ms = " ST_NOW " + $2::bigint"
            " WHERE seq = (SELECT seq FROM jobs WHERE state = 'queued' OR (state = 'running'"
            " AND lease_expires_ms < " ST_NOW
            " AND attempts < $3::int) ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED) RETURNING",
            kColumns)
            .c_str(),
        {owner_, lease_ms_, max});
    if (s.size() == 0) return std::nullopt;
    JobRecord r = ReadRecord(s, 0);
    std::lock_guard<std::mutex> held(renew_mutex_);
    held_[r.id] = ++claims_;
    return r;
  }

  bool UpdateProgress(const std::string& id, const std::string& progress) override {
    return Resending(pool_, [&](Connection& db, bool) {
      return db.Exec(
                   "UPDATE jobs SET progress = $2 WHERE id = $1 AND state = 'running'"
                   " AND lease_owner = $3",
                   {id, progress, owner_})
                 .changed() > 0;
    });
  }

  bool Finish(const std::string& id, JobState state, const std::string& result,
              const std::string& error, const proto::ResultListFields& /*list*/) override {
    if (state != JobState::kSucceeded && state != JobState::kFailed) {
      throw std::invalid_argument("job store: Finish takes succeeded or failed");
    }
    Release(id);
    // Sent again ($6), a row that holds this outcome already is the first try's, committed.
    return Resending(pool_, [&](Connection& db, bool again) {
      return db.Exec(
                   "UPDATE jobs SET state = $2, result = $3, error = $4, finished_ms ="
                   " CASE WHEN state = 'running' THEN " ST_NOW
                   " ELSE finished_ms END WHERE id = $1 AND lease_owner = $5"
                   " AND (state = 'running' OR ($6::boolean AND state = $2 AND result = $3"
                   " AND error = $4))",
                   {id, ToString(state), result, error, owner_, again ? "true" : "false"})
                 .changed() > 0;
    });
  }

  bool Cancel(const std::string& id) override {
    return pool_.Acquire()
               ->Exec("UPDATE jobs SET state = 'cancelled', finished_ms = " ST_NOW
                      " WHERE id = $1 AND state IN ('queued', 'running')",
                      {id})
               .changed() > 0;
  }

  bool Requeue(const std::string& id) override {
    Release(id);
    return pool_.Acquire()
               ->Exec(
                   "UPDATE jobs SET state = 'queued', started_ms = 0, progress = '{}',"
                   " attempts = GREATEST(attempts - 1, 0), lease_expires_ms = 0"
                   " WHERE id = $1 AND state = 'running' AND lease_owner = $2",
                   {id, owner_})
               .changed() > 0;
  }

  int RecoverInterrupted(int max_attempts) override {
    const std::string max = std::to_string(max_attempts);
    auto db = pool_.Acquire();
    FailWornOut(*db, max);
    // Expired, or this instance's own and not handed out: never a live daemon's job.
    std::vector<std::string> held;
    {
      std::lock_guard<std::mutex> h(renew_mutex_);
      held.reserve(held_.size());
      for (const auto& [id, claim] : held_) held.push_back(id);
    }
    return db
        ->Exec(
            "UPDATE jobs SET state = 'queued', started_ms = 0, lease_expires_ms = 0"
            " WHERE state = 'running' AND attempts < $2::int AND (lease_expires_ms < " ST_NOW
            " OR (lease_owner = $1 AND NOT id = ANY($3::text[])))",
            {owner_, max, TextArray(held)})
        .changed();
  }

  int Count(JobState state) override {
    return static_cast<int>(
        pool_.Acquire()
            ->Exec("SELECT COUNT(*) FROM jobs WHERE state = $1", {ToString(state)}, true)
            .Int(0, 0));
  }

  ExecutionRecord CreateExecution(const std::string& job, const std::string& driver,
                                  int cycles) override {
    const Rows s = pool_.Acquire()->Exec(
        Sql("INSERT INTO executions (id, job, driver, state, cycles, created_ms,"
            " owner) VALUES ($1, $2, $3, 'dispatched', $4, " ST_NOW ", $5) RETURNING",
            kExecutionColumns)
            .c_str(),
        {NewId(), job, driver, std::to_string(cycles), owner_});
    return ReadExecution(s, 0);
  }

  std::optional<ExecutionRecord> GetExecution(const std::string& id) override {
    const Rows s = pool_.Acquire()->Exec(
        Sql("SELECT", kExecutionColumns, "FROM executions WHERE id = $1").c_str(), {id}, true);
    if (s.size() == 0) return std::nullopt;
    return ReadExecution(s, 0);
  }

  std::vector<ExecutionRecord> ExecutionsOf(const std::string& job) override {
    const Rows s = pool_.Acquire()->Exec(
        Sql("SELECT", kExecutionColumns, "FROM executions WHERE job = $1 ORDER BY seq").c_str(),
        {job}, true);
    std::vector<ExecutionRecord> out;
    out.reserve(static_cast<std::size_t>(s.size()));
    for (int i = 0; i < s.size(); ++i) out.push_back(ReadExecution(s, i));
    return out;
  }

  bool UpdateExecution(const std::string& id, ExecutionState state, const std::string& reason,
                       const std::string& report) override {
    return pool_.Acquire()
               ->Exec(
                   "UPDATE executions SET state = $2, reason = $3, report = $4, finished_ms ="
                   " CASE WHEN $5::boolean THEN " ST_NOW
                   " ELSE 0 END WHERE id = $1 AND state IN ('dispatched', 'running')",
                   {id, ToString(state), reason, report, IsFinal(state) ? "true" : "false"})
               .changed() > 0;
  }

  bool AppendTelemetry(const std::string& id, const std::string& batch, std::int64_t samples,
                       std::int64_t max_samples) override {
    // One statement: the count grows and the batch is stored together, or neither.
    return pool_.Acquire()
               ->Exec(
                   "WITH grown AS (UPDATE executions SET telemetry_samples = telemetry_samples +"
                   " $2::bigint WHERE id = $1 AND telemetry_samples + $2::bigint <= $3::bigint"
                   " RETURNING id) INSERT INTO telemetry (execution, batch)"
                   " SELECT id, $4 FROM grown",
                   {id, std::to_string(samples), std::to_string(max_samples), batch})
               .changed() > 0;
  }

  std::vector<std::string> Telemetry(const std::string& id) override {
    const Rows s = pool_.Acquire()->Exec(
        "SELECT batch FROM telemetry WHERE execution = $1 ORDER BY seq", {id}, true);
    std::vector<std::string> out;
    out.reserve(static_cast<std::size_t>(s.size()));
    for (int i = 0; i < s.size(); ++i) out.push_back(s.Text(i, 0));
    return out;
  }

  int AbortUnfinishedExecutions(const std::string& reason) override {
    return AbortOrphans(*pool_.Acquire(), reason, true);
  }

 private:
  static std::string TextArray(const std::vector<std::string>& ids) {
    std::string out = "{";
    for (const std::string& id : ids) out += (out.size() > 1 ? ",\"" : "\"") + id + "\"";
    return out + "}";
  }

  static void FailWornOut(Connection& db, const std::string& max) {
    db.Exec("UPDATE jobs SET state = 'failed', finished_ms = " ST_NOW
            ", error = $2 WHERE state = 'running' AND attempts >= $1::int"
            " AND lease_expires_ms < " ST_NOW,
            {max, kInterrupted});
  }

  // The unfinished executions of dead daemons, and (`own`) this instance's too.
  int AbortOrphans(Connection& db, const std::string& reason, bool own) {
    return db
        .Exec("UPDATE executions SET state = 'aborted', reason = $2, finished_ms = " ST_NOW
              " WHERE state IN ('dispatched', 'running') AND (($3::boolean AND owner = $1)"
              " OR (" ST_ORPHANED "))",
              {owner_, reason, own ? "true" : "false"})
        .changed();
  }

  void Heartbeat(Connection& db) {
    db.Exec("INSERT INTO daemons (owner, expires_ms) VALUES ($1, " ST_NOW
            " + $2::bigint) ON CONFLICT (owner) DO UPDATE SET expires_ms = EXCLUDED.expires_ms",
            {owner_, lease_ms_});
  }

  void Release(const std::string& id) {
    std::lock_guard<std::mutex> lock(renew_mutex_);
    held_.erase(id);
  }

  // The lease thread, on its own connection so that a slow call never delays a renewal.
  void RenewLeases() {
    const auto period = std::max(options_.lease / 3, std::chrono::milliseconds(1));
    std::unique_lock<std::mutex> lock(renew_mutex_);
    while (!renew_wake_.wait_for(lock, period, [this] { return stop_; })) {
      const std::map<std::string, std::uint64_t> snapshot = held_;
      lock.unlock();
      std::vector<std::string> held;
      held.reserve(snapshot.size());
      for (const auto& [id, claim] : snapshot) held.push_back(id);
      std::map<std::string, std::uint64_t> lost = snapshot;
      try {
        const Rows renewed = renewer_db_.Exec(
            "UPDATE jobs SET lease_expires_ms = " ST_NOW
            " + $2::bigint WHERE lease_owner = $1 AND state = 'running' AND id = ANY($3::text[])"
            " RETURNING id",
            {owner_, lease_ms_, TextArray(held)});
        for (int i = 0; i < renewed.size(); ++i) lost.erase(renewed.Text(i, 0));
        Heartbeat(renewer_db_);
        AbortOrphans(renewer_db_, "the daemon running it stopped", false);
        renewer_db_.Exec("DELETE FROM daemons WHERE expires_ms < " ST_NOW " - 3600000", {});
      } catch (const std::exception&) {
        lost.clear();  // unknown: keep holding; the next round reconnects
      }
      lock.lock();
      // Finished, cancelled or taken over: no longer ours to renew (unless claimed again since).
      for (const auto& [id, claim] : lost) {
        const auto it = held_.find(id);
        if (it != held_.end() && it->second == claim) held_.erase(it);
      }
    }
  }

  const PostgresStoreOptions options_;
  const std::string owner_;
  const std::string lease_ms_;
  ConnectionPool pool_;
  Connection renewer_db_;

  std::mutex renew_mutex_;  // guards held_ and stop_
  std::condition_variable renew_wake_;
  // Claimed here and not yet finished or requeued, with the claim's number.
  std::map<std::string, std::uint64_t> held_;
  std::uint64_t claims_ = 0;
  bool stop_ = false;
  std::thread renewer_;
};

}  // namespace

std::unique_ptr<JobStore> OpenPostgresJobStore(const PostgresStoreOptions& options) {
  if (options.conninfo.empty()) throw std::invalid_argument("job store: no PostgreSQL conninfo");
  if (options.lease.count() < 30) throw std::invalid_argument("job store: a lease under 30 ms");
  if (options.max_attempts < 1) throw std::invalid_argument("job store: max_attempts below 1");
  return std::make_unique<PostgresJobStore>(options);
}

std::string RedactedConninfo(const std::string& conninfo) {
  std::string out = conninfo;
  const auto scheme = out.find("://");
  if (scheme != std::string::npos) {
    // postgres://user:password@host...: the password ends at the authority's last '@'.
    const auto start = scheme + 3;
    const auto end = std::min(out.find_first_of("/?", start), out.size());
    const auto at = out.rfind('@', end);
    const auto colon = out.find(':', start);
    if (at != std::string::npos && at >= start && colon < at) {
      out.replace(colon + 1, at - colon - 1, "***");
    }
  }
  // password=... as a URL parameter or a key=value pair.
  for (std::size_t at = out.find("password="); at != std::string::npos;
       at = out.find("password=", at + 1)) {
    const auto value = at + 9;
    const auto end = std::min(out.find_first_of("& ", value), out.size());
    out.replace(value, end - value, "***");
  }
  return out;
}

}  // namespace springtune::server

#undef ST_ORPHANED
#undef ST_NOW
