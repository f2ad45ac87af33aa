// What the PostgreSQL job store adds to the JobStore contract (job_store_test.cpp holds it to
// the rest), with two or more store instances on one database as several daemons would be:
// each job claimed once by concurrent claimers, leases that a live store renews and a dead
// one's lapse into another's claim (attempts + 1, then "interrupted"), an old owner that can no
// longer finish, recovery and executions that leave a live daemon's work alone, reads that do
// not wait on writes, calls resent when their connection was cut, and errors.
#include <gtest/gtest.h>

#include <libpq-fe.h>

#include <chrono>
#include <future>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "postgres_cluster.hpp"
#include "springtune/server/job_store.hpp"

namespace springtune::server {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class PostgresJobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      url_ = springtune::testing::SharedPostgresCluster().CreateDatabase();
    } catch (const std::exception& e) {
      FAIL() << e.what();
    }
  }
  std::unique_ptr<JobStore> Open(std::chrono::milliseconds lease = 10s, int max_attempts = 3,
                                 const std::string& owner = "") const {
    PostgresStoreOptions options;
    options.conninfo = url_;
    options.lease = lease;
    options.max_attempts = max_attempts;
    options.owner = owner;
    return OpenPostgresJobStore(options);
  }
  // Claims through `store` until a job comes or `timeout` passes.
  static std::optional<JobRecord> ClaimWithin(JobStore& store, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      if (auto job = store.ClaimNext()) return job;
      std::this_thread::sleep_for(50ms);
    }
    return std::nullopt;
  }

  std::string url_;
};

TEST_F(PostgresJobStoreTest, FourClaimersOnTwoStoresTakeEachOfTwoHundredJobsOnce) {
  auto a = Open();
  auto b = Open();
  for (int i = 0; i < 100; ++i) {
    a->Submit("{}", "", {});
    b->Submit("{}", "", {});
  }
  std::vector<std::vector<std::string>> claimed(4);
  std::vector<std::thread> threads;
  threads.reserve(4);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      JobStore& store = t % 2 == 0 ? *a : *b;
      while (auto job = store.ClaimNext()) {
        claimed[t].push_back(job->id);
        store.Finish(job->id, JobState::kSucceeded, R"({"by": )" + std::to_string(t) + "}", "", {});
      }
    });
  }
  for (auto& th : threads) th.join();
  std::set<std::string> all;
  std::size_t total = 0;
  for (const auto& c : claimed) {
    total += c.size();
    all.insert(c.begin(), c.end());
  }
  // Both stores got work: neither waited on the other's row locks (SKIP LOCKED). The two
  // claimers of one store share its connection, so one of them may take all of that store's
  // jobs (seen under a loaded ctest -j2).
  EXPECT_GT(claimed[0].size() + claimed[2].size(), 0u);
  EXPECT_GT(claimed[1].size() + claimed[3].size(), 0u);
  EXPECT_EQ(total, 200u);
  EXPECT_EQ(all.size(), 200u);  // no job claimed twice
  // Every outcome is visible through the other store too.
  EXPECT_EQ(b->Count(JobState::kSucceeded), 200);
  const int first = claimed[0].empty() ? 2 : 0;
  const std::string& one = claimed[first].front();
  EXPECT_EQ(b->Get(one)->result, R"({"by": )" + std::to_string(first) + "}");
  EXPECT_EQ(b->Get(one)->attempts, 1);
}

TEST_F(PostgresJobStoreTest, ALiveStoreKeepsItsLeaseAndOnlyItsOwnerMayFinish) {
  auto a = Open(600ms);
  auto b = Open(600ms);
  const std::string id = a->Submit("{}", "", {}).job.id;
  ASSERT_EQ(a->ClaimNext()->id, id);
  std::this_thread::sleep_for(1500ms);  // 2.5 leases: renewed meanwhile
  EXPECT_FALSE(b->ClaimNext());
  EXPECT_EQ(b->RecoverInterrupted(3), 0);  // a live daemon's job is not "interrupted"
  EXPECT_FALSE(b->UpdateProgress(id, R"({"iteration": 1})"));
  EXPECT_FALSE(b->Finish(id, JobState::kSucceeded, "{}", "", {}));
  EXPECT_FALSE(b->Requeue(id));
  EXPECT_TRUE(a->UpdateProgress(id, R"({"iteration": 2})"));
  EXPECT_TRUE(b->Cancel(id));  // any daemon may cancel
  EXPECT_EQ(a->Get(id)->state, JobState::kCancelled);
  EXPECT_FALSE(a->Finish(id, JobState::kSucceeded, "{}", "", {}));
}

TEST_F(PostgresJobStoreTest, ADeadStoresLeaseLapsesIntoAnotherClaimThenFailsInterrupted) {
  constexpr auto kLease = 700ms;
  std::string id;
  {
    auto dead = Open(kLease, 2, "daemon-one");
    id = dead->Submit("{}", "", {}).job.id;
    ASSERT_EQ(dead->ClaimNext()->attempts, 1);
  }  // gone without finishing: as a kill -9 would leave it
  auto other = Open(kLease, 2);
  EXPECT_FALSE(other->ClaimNext());  // the lease still runs
  const auto taken = ClaimWithin(*other, 5s);
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken->id, id);
  EXPECT_EQ(taken->attempts, 2);
  {
    // The first owner, back from the dead (same identity), may not overwrite the new attempt.
    auto ghost = Open(kLease, 2, "daemon-one");
    EXPECT_FALSE(ghost->Finish(id, JobState::kSucceeded, R"({"stale": true})", "", {}));
    EXPECT_FALSE(ghost->UpdateProgress(id, "{}"));
    EXPECT_FALSE(ghost->Requeue(id));
  }
  EXPECT_TRUE(other->UpdateProgress(id, R"({"iteration": 7})"));
  other.reset();  // dies too, at attempt 2 of 2
  auto last = Open(kLease, 2);
  EXPECT_FALSE(ClaimWithin(*last, 2s));  // worn out: failed, not claimed a third time
  const JobRecord failed = *last->Get(id);
  EXPECT_EQ(failed.state, JobState::kFailed);
  EXPECT_EQ(failed.attempts, 2);
  EXPECT_NE(failed.error.find("\"interrupted\""), std::string::npos) << failed.error;
  EXPECT_EQ(failed.progress, R"({"iteration": 7})");
}

TEST_F(PostgresJobStoreTest, RecoverInterruptedRequeuesOnlyExpiredLeases) {
  auto live = Open(600ms);
  const std::string mine = live->Submit("{}", "", {}).job.id;
  const std::string orphan = live->Submit("{}", "", {}).job.id;
  ASSERT_EQ(live->ClaimNext()->id, mine);
  for (int round = 1; round <= 2; ++round) {
    {
      auto dead = Open(600ms);
      const auto taken = dead->ClaimNext();
      ASSERT_TRUE(taken);
      ASSERT_EQ(taken->id, orphan);
      EXPECT_EQ(taken->attempts, round);
    }
    std::this_thread::sleep_for(900ms);
    // A daemon starting now: the dead one's job comes back to the queue while it has attempts
    // left (2 of them), and fails "interrupted" after; the live one's job stays running.
    auto restarted = Open(600ms);
    EXPECT_EQ(restarted->RecoverInterrupted(2), round == 1 ? 1 : 0);
    EXPECT_EQ(restarted->Get(mine)->state, JobState::kRunning);
    const JobRecord back = *restarted->Get(orphan);
    EXPECT_EQ(back.state, round == 1 ? JobState::kQueued : JobState::kFailed);
    EXPECT_EQ(back.attempts, round);
  }
  EXPECT_NE(live->Get(orphan)->error.find("\"interrupted\""), std::string::npos);
  EXPECT_TRUE(live->Finish(mine, JobState::kSucceeded, "{}", "", {}));
}

TEST_F(PostgresJobStoreTest, ExecutionsOfALiveDaemonAreLeftAloneAndADeadOnesAborted) {
  auto a = Open(600ms);
  auto b = Open(600ms);
  const std::string job = a->Submit("{}", "", {}).job.id;
  const std::string on_a = a->CreateExecution(job, "arm-a", 1).id;
  std::string on_dead;
  {
    auto dead = Open(600ms);
    on_dead = dead->CreateExecution(job, "arm-dead", 1).id;
    EXPECT_TRUE(dead->UpdateExecution(on_dead, ExecutionState::kRunning, "", ""));
  }
  EXPECT_EQ(b->AbortUnfinishedExecutions("restarted"), 1);  // the dead one's, not a's
  EXPECT_EQ(b->GetExecution(on_dead)->state, ExecutionState::kAborted);
  EXPECT_EQ(b->GetExecution(on_a)->state, ExecutionState::kDispatched);
  EXPECT_EQ(b->ExecutionsOf(job).size(), 2u);
  EXPECT_TRUE(a->AppendTelemetry(on_a, R"({"t": [0]})", 1, 2));
  EXPECT_EQ(b->Telemetry(on_a), std::vector<std::string>{R"({"t": [0]})"});
  EXPECT_FALSE(b->AppendTelemetry(on_a, "{}", 2, 2));  // over the cap, whoever asks
  EXPECT_TRUE(a->UpdateExecution(on_a, ExecutionState::kCompleted, "", R"({"cycles": 1})"));
  EXPECT_EQ(b->GetExecution(on_a)->report, R"({"cycles": 1})");
}

TEST_F(PostgresJobStoreTest, ConcurrentSubmitsWithOneIdempotencyKeyMakeOneJob) {
  auto a = Open();
  auto b = Open();
  std::vector<std::string> ids(8);
  std::vector<std::thread> threads;
  threads.reserve(8);
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back(
        [&, t] { ids[t] = (t % 2 ? *a : *b).Submit("{}", "same-key", {}).job.id; });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(std::set<std::string>(ids.begin(), ids.end()).size(), 1u);
  EXPECT_EQ(a->Count(JobState::kQueued), 1);
}

// Runs `sql` on the test's own connection `conn`; false (with the reason printed) on an error.
bool RunSql(PGconn* conn, const std::string& sql) {
  PGresult* r = PQexec(conn, sql.c_str());
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK || PQresultStatus(r) == PGRES_TUPLES_OK;
  if (!ok) ADD_FAILURE() << sql << ": " << PQerrorMessage(conn);
  PQclear(r);
  return ok;
}

// Issue 18: one connection behind one mutex made every read wait for any write in flight, here
// a finish waiting on a row lock that another client holds.
TEST_F(PostgresJobStoreTest, AReadDoesNotQueueBehindAWriteThatWaitsOnALock) {
  auto store = Open();
  const std::string id = store->Submit("{}", "", {}).job.id;
  ASSERT_TRUE(store->ClaimNext());
  PGconn* locker = PQconnectdb(url_.c_str());
  ASSERT_TRUE(RunSql(locker, "BEGIN"));
  ASSERT_TRUE(RunSql(locker, "SELECT 1 FROM jobs WHERE id = '" + id + "' FOR UPDATE"));
  auto finish = std::async(std::launch::async,
                           [&] { return store->Finish(id, JobState::kSucceeded, "{}", "", {}); });
  std::this_thread::sleep_for(200ms);  // the finish now waits for the row lock
  auto read = std::async(std::launch::async, [&] { return store->Get(id); });
  const bool answered = read.wait_for(3s) == std::future_status::ready;
  EXPECT_TRUE(answered) << "the read waited behind the write";
  RunSql(locker, "COMMIT");
  PQfinish(locker);
  EXPECT_TRUE(finish.get());
  const auto job = read.get();
  ASSERT_TRUE(job);
  if (answered) {
    EXPECT_EQ(job->state, JobState::kRunning);  // read before the finish committed
  }
}

// Issue 18: a restart of the server breaks every connection of the store. The next call on
// each reconnects, and the calls that are safe to send twice are sent again instead of failing:
// progress, finish and submit here, each after every connection of the store was cut.
TEST_F(PostgresJobStoreTest, CallsCutOffWithTheirConnectionAreSentAgainOnANewOne) {
  auto store = Open();
  PGconn* admin = PQconnectdb(url_.c_str());
  const auto cut = [&] {
    RunSql(admin,
           "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name ="
           " 'springtuned' AND datname = current_database()");
  };
  const std::string id = store->Submit("{}", "", {}).job.id;
  ASSERT_TRUE(store->ClaimNext());
  cut();
  EXPECT_TRUE(store->UpdateProgress(id, R"({"iteration": 1})"));
  cut();
  EXPECT_TRUE(store->Finish(id, JobState::kSucceeded, R"({"ok": true})", "", {}));
  EXPECT_EQ(store->Get(id)->state, JobState::kSucceeded);
  cut();
  const SubmitOutcome first = store->Submit("{}", "cut-1", {});
  EXPECT_FALSE(first.existed);
  cut();
  const SubmitOutcome again = store->Submit("{}", "cut-1", {});
  EXPECT_TRUE(again.existed);
  EXPECT_EQ(again.job.id, first.job.id);
  EXPECT_EQ(store->Count(JobState::kQueued), 1);
  PQfinish(admin);
}

TEST(PostgresJobStore, AnUnreachableServerAndBadOptionsAreClearErrors) {
  PostgresStoreOptions options;
  options.conninfo = "postgres://postgres@127.0.0.1:1/none";
  try {
    OpenPostgresJobStore(options);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1"), std::string::npos) << e.what();
  }
  options.lease = std::chrono::milliseconds(0);
  EXPECT_THROW(OpenPostgresJobStore(options), std::invalid_argument);
  EXPECT_THROW(OpenPostgresJobStore(PostgresStoreOptions{}), std::invalid_argument);
}

TEST(PostgresJobStore, RedactionHidesEveryFormOfPassword) {
  EXPECT_EQ(RedactedConninfo("postgres://lab:s3cr@t@db.lab:5432/jobs"),
            "postgres://lab:***@db.lab:5432/jobs");
  EXPECT_EQ(RedactedConninfo("postgresql://lab@db/jobs?password=x&sslmode=require"),
            "postgresql://lab@db/jobs?password=***&sslmode=require");
  EXPECT_EQ(RedactedConninfo("host=db password=x user=lab"), "host=db password=*** user=lab");
  EXPECT_EQ(RedactedConninfo("postgres://db:5432/jobs"), "postgres://db:5432/jobs");
  EXPECT_EQ(RedactedConninfo("postgres://lab@[::1]:5432/jobs"), "postgres://lab@[::1]:5432/jobs");
}

}  // namespace
}  // namespace springtune::server
