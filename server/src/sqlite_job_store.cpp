// The embedded SQLite job store (job_store.hpp). SQLite rather than a hand-written log: it is
// a Debian package (libsqlite3-dev), crash-safe in WAL mode, and queries like "oldest queued"
// and "newest first, paged" come for free.
//
// Commit settings (issue 17): in WAL mode a commit is in the log file when it returns, so a
// kill -9 of the daemon loses nothing whatever `synchronous` says; what synchronous=FULL adds
// is an fsync per commit against a power cut. The submit, the one answer a client acts on
// (202: "we have it"), keeps it; the daemon's own writes (claims, progress, outcomes) commit
// with NORMAL, which syncs at checkpoints: a power cut may undo the last of them, and the
// restart then requeues the job, as after a crash mid-solve.
//
// Reads (issue 17): one writing connection behind a mutex, and a read-only connection per
// thread that reads (WAL lets readers and the writer go on at once), so that the HTTP threads'
// GETs wait neither for each other nor for a commit.
#include <sqlite3.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "random_id.hpp"
#include "springtune/server/job_store.hpp"

namespace springtune::server {
namespace {

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

using detail::NewId;

// The store's prepared statements, kept for the life of the connection: preparing the SQL
// again on every call was a fifth of the daemon's CPU on a stream of GETs (bench/README.md).
// Used under the store's mutex only. A statement still in use when the same SQL is asked for
// again (none of the store's calls nests one in itself) is prepared afresh and finalised after.
class StatementCache {
 public:
  explicit StatementCache(sqlite3*& db) : db_(db) {}
  ~StatementCache() { Clear(); }
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;

  // A statement of `sql`, reset, with no bindings; `cached` says whether to Give it back.
  sqlite3_stmt* Take(const std::string& sql, bool* cached) {
    auto it = idle_.find(sql);
    if (it != idle_.end()) {
      sqlite3_stmt* stmt = it->second;
      idle_.erase(it);
      in_use_.insert(sql);
      *cached = true;
      return stmt;
    }
    sqlite3_stmt* stmt = nullptr;
    if (sqlite3_prepare_v3(db_, sql.c_str(), -1, SQLITE_PREPARE_PERSISTENT, &stmt, nullptr) !=
        SQLITE_OK) {
      sqlite3_finalize(stmt);
      throw StoreFailure(std::string("job store: ") + sqlite3_errmsg(db_));
    }
    *cached = in_use_.insert(sql).second;
    return stmt;
  }
  void Give(const std::string& sql, sqlite3_stmt* stmt) {
    sqlite3_reset(stmt);
    sqlite3_clear_bindings(stmt);
    in_use_.erase(sql);
    idle_.emplace(sql, stmt);
  }
  // Finalises every idle statement: before the connection closes.
  void Clear() {
    for (auto& [sql, stmt] : idle_) sqlite3_finalize(stmt);
    idle_.clear();
  }
  sqlite3* db() const { return db_; }

 private:
  sqlite3*& db_;
  std::unordered_map<std::string, sqlite3_stmt*> idle_;
  std::unordered_set<std::string> in_use_;  // taken from the cache's SQL, not yet given back
};

// A statement of the cache for one call, handed back (reset) on scope exit.
class Statement {
 public:
  Statement(StatementCache& cache, const std::string& sql)
      : cache_(cache), sql_(sql), db_(cache.db()), stmt_(cache.Take(sql_, &cached_)) {}
  ~Statement() {
    if (cached_) {
      cache_.Give(sql_, stmt_);
    } else {
      sqlite3_finalize(stmt_);
    }
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int i, const std::string& v) {
    sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& Bind(int i, std::int64_t v) {
    sqlite3_bind_int64(stmt_, i, v);
    return *this;
  }
  // NULL when absent or empty: the list reads a missing member as NULL.
  Statement& Bind(int i, const std::optional<double>& v) {
    if (v) {
      sqlite3_bind_double(stmt_, i, *v);
    } else {
      sqlite3_bind_null(stmt_, i);
    }
    return *this;
  }
  Statement& BindTextOrNull(int i, const std::string& v) {
    if (v.empty()) {
      sqlite3_bind_null(stmt_, i);
      return *this;
    }
    return Bind(i, v);
  }
  // True while a row is available.
  bool Step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw StoreFailure(std::string("job store: ") + sqlite3_errmsg(db_));
  }
  std::string Text(int col) const {
    const unsigned char* t = sqlite3_column_text(stmt_, col);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  std::int64_t Int(int col) const { return sqlite3_column_int64(stmt_, col); }
  std::optional<double> Double(int col) const {
    if (sqlite3_column_type(stmt_, col) == SQLITE_NULL) return std::nullopt;
    return sqlite3_column_double(stmt_, col);
  }

 private:
  StatementCache& cache_;
  std::string sql_;
  bool cached_ = false;
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kColumns =
    "id, state, task, progress, result, error, idempotency_key, attempts, created_ms, "
    "started_ms, finished_ms";

// The list's members of a task and of a result document as SQL over the stored document `doc`
// (guarded by json_valid: an upgrade never fails on one row): only to fill in the list columns
// of a store an older daemon made (AddListColumns). A running daemon is given them by proto
// (list_fields.hpp) with every submit and finish, and stores them as they are.
std::string TaskListColumns(const std::string& doc) {
  const std::string valid = "CASE WHEN json_valid(" + doc + ") THEN ";
  return valid + "json_extract(" + doc + ", '$.name') END, " + valid + "json_extract(" + doc +
         ", '$.index') END, " + valid + "json_extract(" + doc + ", '$.actuator.type') END," +
         " CASE WHEN NOT json_valid(" + doc + ") THEN NULL" + " WHEN json_type(" + doc +
         ", '$.trajectory.optimize') IS NOT NULL THEN 'optimize'" + " WHEN json_type(" + doc +
         ", '$.trajectory.samples') IS NOT NULL THEN 'samples'" + " WHEN json_type(" + doc +
         ", '$.trajectory.fourier') IS NOT NULL THEN 'fourier' END";
}

std::string ResultListColumns(const std::string& doc) {
  const std::string valid = "CASE WHEN json_valid(" + doc + ") THEN ";
  return valid + "json_extract(" + doc + ", '$.savings_vs_rigid') END, " + valid + "json_extract(" +
         doc + ", '$.stiffness') END";
}

constexpr const char* kTaskListNames = "list_name, list_index, list_actuator, list_trajectory";
constexpr const char* kResultListNames = "list_savings, list_stiffness";

constexpr const char* kSummaryColumns =
    "SELECT id, state, attempts, created_ms, started_ms, finished_ms, list_name, list_index,"
    " list_actuator, list_trajectory, list_savings, list_stiffness";

JobRecord ReadRecord(const Statement& s) {
  JobRecord r;
  r.id = s.Text(0);
  r.state = JobStateFromString(s.Text(1)).value_or(JobState::kFailed);
  r.task = s.Text(2);
  r.progress = s.Text(3);
  r.result = s.Text(4);
  r.error = s.Text(5);
  r.idempotency_key = s.Text(6);
  r.attempts = static_cast<int>(s.Int(7));
  r.created_ms = s.Int(8);
  r.started_ms = s.Int(9);
  r.finished_ms = s.Int(10);
  return r;
}

constexpr const char* kExecutionColumns =
    "id, job, driver, state, cycles, reason, report, telemetry_samples, created_ms, finished_ms";

std::optional<ExecutionState> ExecutionStateFromString(const std::string& text) {
  for (ExecutionState s :
       {ExecutionState::kDispatched, ExecutionState::kRunning, ExecutionState::kCompleted,
        ExecutionState::kRefused, ExecutionState::kAborted}) {
    if (text == ToString(s)) return s;
  }
  return std::nullopt;
}

ExecutionRecord ReadExecution(const Statement& s) {
  ExecutionRecord e;
  e.id = s.Text(0);
  e.job = s.Text(1);
  e.driver = s.Text(2);
  e.state = ExecutionStateFromString(s.Text(3)).value_or(ExecutionState::kAborted);
  e.cycles = static_cast<int>(s.Int(4));
  e.reason = s.Text(5);
  e.report = s.Text(6);
  e.telemetry_samples = s.Int(7);
  e.created_ms = s.Int(8);
  e.finished_ms = s.Int(9);
  return e;
}

class SqliteJobStore : public JobStore {
 public:
  explicit SqliteJobStore(const std::string& path) {
    if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
        SQLITE_OK) {
      const std::string why = db_ ? sqlite3_errmsg(db_) : "out of memory";
      sqlite3_close(db_);
      throw StoreFailure("job store: cannot open " + path + ": " + why);
    }
    sqlite3_busy_timeout(db_, 5000);
    Exec("PRAGMA journal_mode=WAL");
    Exec("PRAGMA synchronous=NORMAL");
    Exec(
        "CREATE TABLE IF NOT EXISTS jobs ("
        " seq INTEGER PRIMARY KEY AUTOINCREMENT,"
        " id TEXT NOT NULL UNIQUE,"
        " state TEXT NOT NULL,"
        " task TEXT NOT NULL,"
        " progress TEXT NOT NULL DEFAULT '{}',"
        " result TEXT NOT NULL DEFAULT '',"
        " error TEXT NOT NULL DEFAULT '',"
        " idempotency_key TEXT NOT NULL DEFAULT '',"
        " attempts INTEGER NOT NULL DEFAULT 0,"
        " created_ms INTEGER NOT NULL,"
        " started_ms INTEGER NOT NULL DEFAULT 0,"
        " finished_ms INTEGER NOT NULL DEFAULT 0)");
    Exec(
        "CREATE UNIQUE INDEX IF NOT EXISTS jobs_idempotency ON jobs(idempotency_key)"
        " WHERE idempotency_key != ''");
    Exec("CREATE INDEX IF NOT EXISTS jobs_state ON jobs(state, seq)");
    AddListColumns();
    // A covering index of the list: a page reads it alone, never a row's documents (a row is
    // ~80 KB of task and result in overflow pages, which the columns after them sit behind).
    Exec(
        "CREATE INDEX IF NOT EXISTS jobs_list ON jobs(seq, id, state, attempts, created_ms,"
        " started_ms, finished_ms, list_name, list_index, list_actuator, list_trajectory,"
        " list_savings, list_stiffness)");
    Exec(
        "CREATE TABLE IF NOT EXISTS executions ("
        " seq INTEGER PRIMARY KEY AUTOINCREMENT,"
        " id TEXT NOT NULL UNIQUE,"
        " job TEXT NOT NULL,"
        " driver TEXT NOT NULL,"
        " state TEXT NOT NULL,"
        " cycles INTEGER NOT NULL,"
        " reason TEXT NOT NULL DEFAULT '',"
        " report TEXT NOT NULL DEFAULT '',"
        " telemetry_samples INTEGER NOT NULL DEFAULT 0,"
        " created_ms INTEGER NOT NULL,"
        " finished_ms INTEGER NOT NULL DEFAULT 0)");
    Exec("CREATE INDEX IF NOT EXISTS executions_job ON executions(job, seq)");
    Exec(
        "CREATE TABLE IF NOT EXISTS telemetry ("
        " seq INTEGER PRIMARY KEY AUTOINCREMENT,"
        " execution TEXT NOT NULL,"
        " batch TEXT NOT NULL)");
    Exec("CREATE INDEX IF NOT EXISTS telemetry_execution ON telemetry(execution, seq)");
  }

  ~SqliteJobStore() override {
    readers_.clear();
    statements_.Clear();
    sqlite3_close(db_);
  }

  SubmitOutcome Submit(const std::string& task, const std::string& key,
                       const proto::TaskListFields& list) override {
    std::lock_guard<std::mutex> lock(mutex_);
    SubmitOutcome out;
    if (!key.empty()) {
      Statement s(statements_,
                  (std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?1"));
      s.Bind(1, key);
      if (s.Step()) {
        out.job = ReadRecord(s);
        out.existed = true;
        return out;
      }
    }
    JobRecord r;
    r.id = NewId();
    r.task = task;
    r.progress = "{}";
    r.idempotency_key = key;
    r.created_ms = NowMs();
    // The one commit synced to the disk (the file header says why).
    Exec("PRAGMA synchronous=FULL");
    try {
      Statement s(statements_,
                  std::string("INSERT INTO jobs (id, state, task, idempotency_key, created_ms, ") +
                      kTaskListNames + ") VALUES (?1, 'queued', ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
      s.Bind(1, r.id).Bind(2, task).Bind(3, key).Bind(4, r.created_ms);
      s.BindTextOrNull(5, list.name).BindTextOrNull(6, list.index);
      s.BindTextOrNull(7, list.actuator).BindTextOrNull(8, list.trajectory).Step();
    } catch (...) {
      Exec("PRAGMA synchronous=NORMAL");
      throw;
    }
    Exec("PRAGMA synchronous=NORMAL");
    out.job = r;
    return out;
  }

  std::optional<JobRecord> FindByIdempotencyKey(const std::string& key) override {
    if (key.empty()) return std::nullopt;
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_,
                (std::string("SELECT ") + kColumns + " FROM jobs WHERE idempotency_key = ?1"));
    s.Bind(1, key);
    if (!s.Step()) return std::nullopt;
    return ReadRecord(s);
  }

  std::optional<JobRecord> Get(const std::string& id) override {
    Statement s(Reader(), (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?1"));
    s.Bind(1, id);
    if (!s.Step()) return std::nullopt;
    return ReadRecord(s);
  }

  std::vector<JobSummary> List(int limit, const std::string& before) override {
    std::vector<JobSummary> out;
    const std::string cut =
        before.empty() ? "" : " WHERE seq < (SELECT seq FROM jobs WHERE id = ?2)";
    Statement s(Reader(), (std::string(kSummaryColumns) + " FROM jobs" + cut +
                           " ORDER BY seq DESC LIMIT ?1"));
    s.Bind(1, static_cast<std::int64_t>(limit));
    if (!before.empty()) s.Bind(2, before);
    while (s.Step()) {
      JobSummary j;
      j.id = s.Text(0);
      j.state = JobStateFromString(s.Text(1)).value_or(JobState::kFailed);
      j.attempts = static_cast<int>(s.Int(2));
      j.created_ms = s.Int(3);
      j.started_ms = s.Int(4);
      j.finished_ms = s.Int(5);
      j.name = s.Text(6);
      j.index = s.Text(7);
      j.actuator = s.Text(8);
      j.trajectory = s.Text(9);
      j.savings_vs_rigid = s.Double(10);
      j.stiffness = s.Text(11);
      out.push_back(std::move(j));
    }
    return out;
  }

  std::optional<JobRecord> ClaimNext() override {
    std::lock_guard<std::mutex> lock(mutex_);
    Exec("BEGIN IMMEDIATE");
    try {
      Statement pick(statements_,
                     "SELECT id FROM jobs WHERE state = 'queued' ORDER BY seq LIMIT 1");
      if (!pick.Step()) {
        Exec("COMMIT");
        return std::nullopt;
      }
      const std::string id = pick.Text(0);
      Statement claim(statements_,
                      "UPDATE jobs SET state = 'running', attempts = attempts + 1,"
                      " started_ms = ?2 WHERE id = ?1");
      claim.Bind(1, id).Bind(2, NowMs()).Step();
      Statement read(statements_, (std::string("SELECT ") + kColumns + " FROM jobs WHERE id = ?1"));
      read.Bind(1, id);
      read.Step();
      JobRecord r = ReadRecord(read);
      Exec("COMMIT");
      return r;
    } catch (...) {
      Exec("ROLLBACK");
      throw;
    }
  }

  bool UpdateProgress(const std::string& id, const std::string& progress) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_, "UPDATE jobs SET progress = ?2 WHERE id = ?1 AND state = 'running'");
    s.Bind(1, id).Bind(2, progress).Step();
    return sqlite3_changes(db_) > 0;
  }

  bool Finish(const std::string& id, JobState state, const std::string& result,
              const std::string& error, const proto::ResultListFields& list) override {
    if (state != JobState::kSucceeded && state != JobState::kFailed) {
      throw std::invalid_argument("job store: Finish takes succeeded or failed");
    }
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_, std::string("UPDATE jobs SET state = ?2, result = ?3, error = ?4,"
                                         " finished_ms = ?5, (") +
                                 kResultListNames +
                                 ") = (?6, ?7) WHERE id = ?1 AND state = 'running'");
    s.Bind(1, id).Bind(2, std::string(ToString(state))).Bind(3, result).Bind(4, error);
    s.Bind(5, NowMs()).Bind(6, list.savings_vs_rigid).BindTextOrNull(7, list.stiffness).Step();
    return sqlite3_changes(db_) > 0;
  }

  bool Cancel(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_,
                "UPDATE jobs SET state = 'cancelled', finished_ms = ?2"
                " WHERE id = ?1 AND state IN ('queued', 'running')");
    s.Bind(1, id).Bind(2, NowMs()).Step();
    return sqlite3_changes(db_) > 0;
  }

  bool Requeue(const std::string& id) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_,
                "UPDATE jobs SET state = 'queued', started_ms = 0, progress = '{}',"
                " attempts = MAX(attempts - 1, 0) WHERE id = ?1 AND state = 'running'");
    s.Bind(1, id).Step();
    return sqlite3_changes(db_) > 0;
  }

  int RecoverInterrupted(int max_attempts) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Exec("BEGIN IMMEDIATE");
    try {
      Statement fail(statements_,
                     "UPDATE jobs SET state = 'failed', finished_ms = ?2, error ="
                     " '{\"error\": {\"code\": \"interrupted\", \"message\": \"the daemon "
                     "stopped during this job too many times\"}}'"
                     " WHERE state = 'running' AND attempts >= ?1");
      fail.Bind(1, static_cast<std::int64_t>(max_attempts)).Bind(2, NowMs()).Step();
      Statement requeue(statements_,
                        "UPDATE jobs SET state = 'queued', started_ms = 0 WHERE state = 'running'");
      requeue.Step();
      const int requeued = sqlite3_changes(db_);
      Exec("COMMIT");
      return requeued;
    } catch (...) {
      Exec("ROLLBACK");
      throw;
    }
  }

  ExecutionRecord CreateExecution(const std::string& job, const std::string& driver,
                                  int cycles) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ExecutionRecord e;
    e.id = NewId();
    e.job = job;
    e.driver = driver;
    e.cycles = cycles;
    e.created_ms = NowMs();
    Statement s(statements_,
                "INSERT INTO executions (id, job, driver, state, cycles, created_ms)"
                " VALUES (?1, ?2, ?3, 'dispatched', ?4, ?5)");
    s.Bind(1, e.id).Bind(2, job).Bind(3, driver).Bind(4, static_cast<std::int64_t>(cycles));
    s.Bind(5, e.created_ms).Step();
    return e;
  }

  std::optional<ExecutionRecord> GetExecution(const std::string& id) override {
    Statement s(Reader(),
                (std::string("SELECT ") + kExecutionColumns + " FROM executions WHERE id = ?1"));
    s.Bind(1, id);
    if (!s.Step()) return std::nullopt;
    return ReadExecution(s);
  }

  std::vector<ExecutionRecord> ExecutionsOf(const std::string& job) override {
    Statement s(Reader(), (std::string("SELECT ") + kExecutionColumns +
                           " FROM executions WHERE job = ?1 ORDER BY seq"));
    s.Bind(1, job);
    std::vector<ExecutionRecord> out;
    while (s.Step()) out.push_back(ReadExecution(s));
    return out;
  }

  bool UpdateExecution(const std::string& id, ExecutionState state, const std::string& reason,
                       const std::string& report) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_,
                "UPDATE executions SET state = ?2, reason = ?3, report = ?4, finished_ms = ?5"
                " WHERE id = ?1 AND state IN ('dispatched', 'running')");
    s.Bind(1, id).Bind(2, std::string(ToString(state))).Bind(3, reason).Bind(4, report);
    s.Bind(5, IsFinal(state) ? NowMs() : std::int64_t{0}).Step();
    return sqlite3_changes(db_) > 0;
  }

  bool AppendTelemetry(const std::string& id, const std::string& batch, std::int64_t samples,
                       std::int64_t max_samples) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Exec("BEGIN IMMEDIATE");
    try {
      Statement grow(statements_,
                     "UPDATE executions SET telemetry_samples = telemetry_samples + ?2"
                     " WHERE id = ?1 AND telemetry_samples + ?2 <= ?3");
      grow.Bind(1, id).Bind(2, samples).Bind(3, max_samples).Step();
      const bool room = sqlite3_changes(db_) > 0;
      if (room) {
        Statement add(statements_, "INSERT INTO telemetry (execution, batch) VALUES (?1, ?2)");
        add.Bind(1, id).Bind(2, batch).Step();
      }
      Exec("COMMIT");
      return room;
    } catch (...) {
      Exec("ROLLBACK");
      throw;
    }
  }

  std::vector<std::string> Telemetry(const std::string& id) override {
    Statement s(Reader(), "SELECT batch FROM telemetry WHERE execution = ?1 ORDER BY seq");
    s.Bind(1, id);
    std::vector<std::string> out;
    while (s.Step()) out.push_back(s.Text(0));
    return out;
  }

  int AbortUnfinishedExecutions(const std::string& reason) override {
    std::lock_guard<std::mutex> lock(mutex_);
    Statement s(statements_,
                "UPDATE executions SET state = 'aborted', reason = ?1, finished_ms = ?2"
                " WHERE state IN ('dispatched', 'running')");
    s.Bind(1, reason).Bind(2, NowMs()).Step();
    return sqlite3_changes(db_);
  }

  int Count(JobState state) override {
    Statement s(Reader(), "SELECT COUNT(*) FROM jobs WHERE state = ?1");
    s.Bind(1, std::string(ToString(state)));
    s.Step();
    return static_cast<int>(s.Int(0));
  }

 private:
  // The list's columns, added to (and filled in for) a store an older daemon made.
  void AddListColumns() {
    bool present = false;
    {
      Statement info(statements_,
                     "SELECT 1 FROM pragma_table_info('jobs') WHERE name = 'list_name'");
      present = info.Step();
    }
    if (present) return;
    Exec("BEGIN IMMEDIATE");
    try {
      for (const char* column :
           {"list_name TEXT", "list_index TEXT", "list_actuator TEXT", "list_trajectory TEXT",
            "list_savings REAL", "list_stiffness TEXT"}) {
        Exec((std::string("ALTER TABLE jobs ADD COLUMN ") + column).c_str());
      }
      Exec((std::string("UPDATE jobs SET (") + kTaskListNames + ", " + kResultListNames + ") = (" +
            TaskListColumns("task") + ", " + ResultListColumns("result") + ")")
               .c_str());
      Exec("COMMIT");
    } catch (...) {
      Exec("ROLLBACK");
      throw;
    }
  }

  void Exec(const char* sql) {
    char* message = nullptr;
    if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
      const std::string why = message ? message : "unknown error";
      sqlite3_free(message);
      throw StoreFailure("job store: " + why + " in: " + sql);
    }
  }

  // A read-only connection and its statements, used by one thread only.
  struct ReadConnection {
    sqlite3* db = nullptr;
    StatementCache statements{db};
    ~ReadConnection() {
      statements.Clear();
      sqlite3_close(db);
    }
  };

  // This thread's read connection to this store, opened on its first read. Found through a
  // thread_local map keyed by the store's serial number (never reused, unlike its address);
  // owned by the store, so that they close with it.
  StatementCache& Reader() {
    thread_local std::unordered_map<std::uint64_t, ReadConnection*> mine;
    if (const auto it = mine.find(serial_); it != mine.end()) return it->second->statements;
    auto reader = std::make_unique<ReadConnection>();
    const char* file = sqlite3_db_filename(db_, "main");
    if (sqlite3_open_v2(file, &reader->db, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr) !=
        SQLITE_OK) {
      const std::string why = reader->db ? sqlite3_errmsg(reader->db) : "out of memory";
      throw StoreFailure(std::string("job store: cannot open a reader of ") + file + ": " + why);
    }
    sqlite3_busy_timeout(reader->db, 5000);
    ReadConnection* raw = reader.get();
    {
      std::lock_guard<std::mutex> lock(readers_mutex_);
      readers_.push_back(std::move(reader));
    }
    mine[serial_] = raw;
    return raw->statements;
  }

  static std::uint64_t NextSerial() {
    static std::atomic<std::uint64_t> serial{0};
    return ++serial;
  }

  std::mutex mutex_;  // the writing connection's
  sqlite3* db_ = nullptr;
  StatementCache statements_{db_};
  const std::uint64_t serial_ = NextSerial();
  std::mutex readers_mutex_;  // taken once per thread, at its first read
  std::vector<std::unique_ptr<ReadConnection>> readers_;
};

}  // namespace

const char* ToString(ExecutionState state) {
  switch (state) {
    case ExecutionState::kDispatched:
      return "dispatched";
    case ExecutionState::kRunning:
      return "running";
    case ExecutionState::kCompleted:
      return "completed";
    case ExecutionState::kRefused:
      return "refused";
    case ExecutionState::kAborted:
      return "aborted";
  }
  return "aborted";
}

bool IsFinal(ExecutionState state) {
  return state != ExecutionState::kDispatched && state != ExecutionState::kRunning;
}

const char* ToString(JobState state) {
  switch (state) {
    case JobState::kQueued:
      return "queued";
    case JobState::kRunning:
      return "running";
    case JobState::kSucceeded:
      return "succeeded";
    case JobState::kFailed:
      return "failed";
    case JobState::kCancelled:
      return "cancelled";
  }
  return "?";
}

std::optional<JobState> JobStateFromString(const std::string& text) {
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    if (text == ToString(s)) return s;
  }
  return std::nullopt;
}

bool IsFinal(JobState state) {
  return state == JobState::kSucceeded || state == JobState::kFailed ||
         state == JobState::kCancelled;
}

std::unique_ptr<JobStore> OpenSqliteJobStore(const std::string& path) {
  return std::make_unique<SqliteJobStore>(path);
}

}  // namespace springtune::server
