// The JobStore contract, held against both implementations (issue 7): the state machine,
// idempotent submits, FIFO claims, paging and the list's summary, requeues, executions that
// survive a reopen, and concurrent use, on SQLite and on a throwaway PostgreSQL server
// (postgres_cluster.hpp). Recovery after a crash differs by design (job_store.hpp): SQLite's is
// tested here, PostgreSQL's leases in postgres_job_store_test.cpp.
#include "springtune/server/job_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "postgres_cluster.hpp"

namespace springtune::server {
namespace {

namespace fs = std::filesystem;

class SqliteJobStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-store-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    path_ = dir_ + "/jobs.db";
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string dir_, path_;
};

enum class Backend { kSqlite, kPostgres };
void PrintTo(Backend b, std::ostream* out) {
  *out << (b == Backend::kSqlite ? "sqlite" : "postgres");
}

// Open() gives a new store over the same data: the same file, or the same database.
class JobStoreTest : public SqliteJobStoreTest, public ::testing::WithParamInterface<Backend> {
 protected:
  void SetUp() override {
    SqliteJobStoreTest::SetUp();
    if (GetParam() == Backend::kPostgres) {
      try {
        url_ = springtune::testing::SharedPostgresCluster().CreateDatabase();
      } catch (const std::exception& e) {
        FAIL() << e.what();
      }
    }
  }
  std::unique_ptr<JobStore> Open() {
    if (GetParam() == Backend::kSqlite) return OpenSqliteJobStore(path_);
    PostgresStoreOptions options;
    options.conninfo = url_;
    return OpenPostgresJobStore(options);
  }

  std::string url_;
};

TEST_P(JobStoreTest, AJobGoesFromQueuedToSucceeded) {
  auto store = Open();
  const SubmitOutcome s = store->Submit(R"({"index": "J2"})", "", {});
  EXPECT_FALSE(s.existed);
  EXPECT_EQ(s.job.id.size(), 32u);
  EXPECT_EQ(s.job.state, JobState::kQueued);
  EXPECT_EQ(store->Count(JobState::kQueued), 1);

  const auto claimed = store->ClaimNext();
  ASSERT_TRUE(claimed);
  EXPECT_EQ(claimed->id, s.job.id);
  EXPECT_EQ(claimed->state, JobState::kRunning);
  EXPECT_EQ(claimed->attempts, 1);
  EXPECT_GT(claimed->started_ms, 0);
  EXPECT_FALSE(store->ClaimNext());  // nothing else queued

  EXPECT_TRUE(store->UpdateProgress(s.job.id, R"({"iteration": 3})"));
  EXPECT_TRUE(store->Finish(s.job.id, JobState::kSucceeded, R"({"stiffness": [0.2]})", "", {}));
  const auto done = store->Get(s.job.id);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, JobState::kSucceeded);
  EXPECT_EQ(done->result, R"({"stiffness": [0.2]})");
  EXPECT_EQ(done->progress, R"({"iteration": 3})");
  EXPECT_EQ(done->task, R"({"index": "J2"})");
  EXPECT_GE(done->finished_ms, done->started_ms);
  // A final job takes no more progress, outcome or cancellation.
  EXPECT_FALSE(store->UpdateProgress(s.job.id, "{}"));
  EXPECT_FALSE(store->Finish(s.job.id, JobState::kFailed, "", "{}", {}));
  EXPECT_FALSE(store->Cancel(s.job.id));
  EXPECT_FALSE(store->Get("no-such-job"));
}

TEST_P(JobStoreTest, CancelStopsQueuedAndRunningJobsAndDropsALateOutcome) {
  auto store = Open();
  const std::string a = store->Submit("{}", "", {}).job.id;
  const std::string b = store->Submit("{}", "", {}).job.id;
  EXPECT_TRUE(store->Cancel(b));  // queued
  const auto running = store->ClaimNext();
  ASSERT_TRUE(running);
  EXPECT_EQ(running->id, a);
  EXPECT_FALSE(store->ClaimNext());  // b was cancelled, not claimable
  EXPECT_TRUE(store->Cancel(a));     // running
  EXPECT_FALSE(store->Finish(a, JobState::kSucceeded, "{}", "", {}));  // the worker was too late
  EXPECT_EQ(store->Get(a)->state, JobState::kCancelled);
  EXPECT_EQ(store->Count(JobState::kCancelled), 2);
}

TEST_P(JobStoreTest, AnIdempotencyKeyReturnsTheSameJob) {
  auto store = Open();
  const SubmitOutcome first = store->Submit(R"({"a": 1})", "key-1", {});
  const SubmitOutcome again = store->Submit(R"({"a": 1})", "key-1", {});
  EXPECT_FALSE(first.existed);
  EXPECT_TRUE(again.existed);
  EXPECT_EQ(again.job.id, first.job.id);
  EXPECT_NE(store->Submit(R"({"a": 1})", "key-2", {}).job.id, first.job.id);
  EXPECT_NE(store->Submit(R"({"a": 1})", "", {}).job.id,
            store->Submit(R"({"a": 1})", "", {}).job.id);
  EXPECT_EQ(store->Count(JobState::kQueued), 4);
}

TEST_P(JobStoreTest, ClaimsAreFirstInFirstOutAndListsNewestFirstInPages) {
  auto store = Open();
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(store->Submit("{}", "", {}).job.id);
  EXPECT_EQ(store->ClaimNext()->id, ids[0]);
  EXPECT_EQ(store->ClaimNext()->id, ids[1]);
  const auto page1 = store->List(3, "");
  ASSERT_EQ(page1.size(), 3u);
  EXPECT_EQ(page1[0].id, ids[6]);
  EXPECT_EQ(page1[2].id, ids[4]);
  const auto page2 = store->List(3, page1.back().id);
  ASSERT_EQ(page2.size(), 3u);
  EXPECT_EQ(page2[0].id, ids[3]);
  const auto page3 = store->List(3, page2.back().id);
  ASSERT_EQ(page3.size(), 1u);
  EXPECT_EQ(page3[0].id, ids[0]);
}

TEST_F(SqliteJobStoreTest, AReopenedStoreKeepsEveryJobAndRequeuesTheInterruptedOnes) {
  std::string done, interrupted, queued, worn_out;
  {
    auto store = OpenSqliteJobStore(path_);
    done = store->Submit("{}", "", {}).job.id;
    interrupted = store->Submit("{}", "", {}).job.id;
    worn_out = store->Submit("{}", "", {}).job.id;
    queued = store->Submit("{}", "", {}).job.id;
    store->ClaimNext();
    store->Finish(done, JobState::kSucceeded, R"({"ok": true})", "", {});
    store->ClaimNext();  // interrupted: running when the daemon "dies"
    store->ClaimNext();  // worn_out: also running, with attempts to be raised below
    // The store object goes away without any shutdown: what was committed must persist.
  }
  {
    // Restart: the two running jobs go back to the queue ahead of the never-started one, and
    // are taken again (attempt 2) before this run "dies" too.
    auto store = OpenSqliteJobStore(path_);
    EXPECT_EQ(store->RecoverInterrupted(3), 2);
    ASSERT_EQ(store->ClaimNext()->id, interrupted);
    ASSERT_EQ(store->ClaimNext()->id, worn_out);
  }
  {
    auto store = OpenSqliteJobStore(path_);
    EXPECT_EQ(store->RecoverInterrupted(3), 2);  // both once more: attempt 3
    store->ClaimNext();
    store->ClaimNext();
    auto worn = store->Get(worn_out);
    EXPECT_EQ(worn->attempts, 3);
  }
  auto store = OpenSqliteJobStore(path_);
  // Attempts 3 for both interrupted jobs now: they fail instead of running a fourth time.
  EXPECT_EQ(store->RecoverInterrupted(3), 0);
  EXPECT_EQ(store->Get(done)->state, JobState::kSucceeded);
  EXPECT_EQ(store->Get(done)->result, R"({"ok": true})");
  EXPECT_EQ(store->Get(worn_out)->state, JobState::kFailed);
  EXPECT_NE(store->Get(worn_out)->error.find("interrupted"), std::string::npos);
  EXPECT_EQ(store->Get(interrupted)->state, JobState::kFailed);
  EXPECT_EQ(store->Get(queued)->state, JobState::kQueued);  // never taken, still waiting
  EXPECT_EQ(store->ClaimNext()->id, queued);
}

TEST_P(JobStoreTest, ConcurrentSubmitsAndClaimsLoseNothingAndClaimEachJobOnce) {
  auto store = Open();
  constexpr int kThreads = 4, kEach = 50;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < kEach; ++i) store->Submit("{}", "", {});
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(store->Count(JobState::kQueued), kThreads * kEach);
  std::vector<std::vector<std::string>> claimed(kThreads);
  threads.clear();
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&, t] {
      while (auto job = store->ClaimNext()) claimed[t].push_back(job->id);
    });
  }
  for (auto& th : threads) th.join();
  std::set<std::string> all;
  std::size_t total = 0;
  for (const auto& c : claimed) {
    total += c.size();
    all.insert(c.begin(), c.end());
  }
  EXPECT_EQ(total, static_cast<std::size_t>(kThreads * kEach));
  EXPECT_EQ(all.size(), total);  // no job claimed twice
}

TEST_P(JobStoreTest, ARequeuedJobRunsAgainWithoutCountingTheStoppedAttempt) {
  auto store = Open();
  const std::string id = store->Submit("{}", "", {}).job.id;
  EXPECT_FALSE(store->Requeue(id));  // queued, not running
  ASSERT_TRUE(store->ClaimNext());
  ASSERT_TRUE(store->UpdateProgress(id, R"({"iteration": 3})"));
  EXPECT_TRUE(store->Requeue(id));
  const JobRecord again = *store->Get(id);
  EXPECT_EQ(again.state, JobState::kQueued);
  EXPECT_EQ(again.attempts, 0);
  EXPECT_EQ(again.progress, "{}");
  EXPECT_EQ(store->ClaimNext()->id, id);
  EXPECT_EQ(store->Get(id)->attempts, 1);
}

TEST_P(JobStoreTest, ExecutionsGoFromDispatchedToAFinalStateAndSurviveAReopen) {
  std::string done, running;
  {
    auto store = Open();
    const std::string job = store->Submit("{}", "", {}).job.id;
    const ExecutionRecord e = store->CreateExecution(job, "arm-1", 5);
    EXPECT_EQ(e.state, ExecutionState::kDispatched);
    EXPECT_EQ(e.id.size(), 32u);
    EXPECT_TRUE(store->UpdateExecution(e.id, ExecutionState::kRunning, "", ""));
    EXPECT_TRUE(store->AppendTelemetry(e.id, R"({"t": [0]})", 1, 10));
    EXPECT_TRUE(store->UpdateExecution(e.id, ExecutionState::kCompleted, "", R"({"cycles": 5})"));
    EXPECT_FALSE(store->UpdateExecution(e.id, ExecutionState::kAborted, "late", ""));  // final
    done = e.id;
    running = store->CreateExecution(job, "arm-2", 1).id;
    EXPECT_EQ(store->ExecutionsOf(job).size(), 2u);
    EXPECT_FALSE(store->GetExecution("nope"));
  }
  auto store = Open();
  EXPECT_EQ(store->AbortUnfinishedExecutions("restarted"), 1);
  const ExecutionRecord a = *store->GetExecution(running);
  EXPECT_EQ(a.state, ExecutionState::kAborted);
  EXPECT_EQ(a.reason, "restarted");
  EXPECT_GT(a.finished_ms, 0);
  const ExecutionRecord c = *store->GetExecution(done);
  EXPECT_EQ(c.state, ExecutionState::kCompleted);
  EXPECT_EQ(c.report, R"({"cycles": 5})");
  EXPECT_EQ(c.telemetry_samples, 1);
  EXPECT_EQ(store->Telemetry(done), std::vector<std::string>{R"({"t": [0]})"});
  EXPECT_FALSE(store->AppendTelemetry(done, "{}", 10, 10));  // over the cap
}

TEST_F(SqliteJobStoreTest, AnUnwritablePathIsAClearError) {
  EXPECT_THROW(OpenSqliteJobStore("/proc/springtune/jobs.db"), std::runtime_error);
}

TEST_P(JobStoreTest, TheListReadsTheTaskAndResultMembersAndNeverFailsOnARow) {
  auto store = Open();
  const std::string optimize =
      store
          ->Submit(R"({"name": "arm A", "index": "JT", "actuator": {"type": "pea"},)"
                   R"( "trajectory": {"optimize": {"harmonics": 3}}})",
                   "", {"arm A", "JT", "pea", "optimize"})
          .job.id;
  const std::string fourier = store
                                  ->Submit(R"({"index": "J2", "trajectory": {"fourier": {}}})", "",
                                           {"", "J2", "", "fourier"})
                                  .job.id;
  const std::string broken = store->Submit("not json {", "", {}).job.id;
  ASSERT_EQ(store->ClaimNext()->id, optimize);
  ASSERT_TRUE(store->Finish(optimize, JobState::kSucceeded,
                            R"({"savings_vs_rigid": 0.25, "stiffness": [0.5, 2]})", "",
                            {0.25, "[0.5,2]"}));
  const auto list = store->List(10, "");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0].id, broken);
  EXPECT_EQ(list[0].name, "");
  EXPECT_EQ(list[0].trajectory, "");
  EXPECT_FALSE(list[0].savings_vs_rigid);
  EXPECT_EQ(list[1].id, fourier);
  EXPECT_EQ(list[1].index, "J2");
  EXPECT_EQ(list[1].trajectory, "fourier");
  EXPECT_TRUE(list[1].stiffness.empty());
  const JobSummary& done = list[2];
  EXPECT_EQ(done.name, "arm A");
  EXPECT_EQ(done.index, "JT");
  EXPECT_EQ(done.actuator, "pea");
  EXPECT_EQ(done.trajectory, "optimize");
  EXPECT_EQ(done.state, JobState::kSucceeded);
  EXPECT_EQ(done.attempts, 1);
  EXPECT_GE(done.finished_ms, done.started_ms);
  ASSERT_TRUE(done.savings_vs_rigid);
  EXPECT_DOUBLE_EQ(*done.savings_vs_rigid, 0.25);
  std::string stiffness;  // the array as JSON text; spacing is the store's own
  for (char c : done.stiffness) {
    if (c != ' ') stiffness += c;
  }
  EXPECT_EQ(stiffness, "[0.5,2]");
  EXPECT_EQ(store->Get(broken)->task, "not json {");  // stored as given
}

INSTANTIATE_TEST_SUITE_P(Stores, JobStoreTest,
                         ::testing::Values(Backend::kSqlite, Backend::kPostgres),
                         [](const ::testing::TestParamInfo<Backend>& info) {
                           return info.param == Backend::kSqlite ? "sqlite" : "postgres";
                         });

TEST(JobState, NamesRoundTrip) {
  for (JobState s : {JobState::kQueued, JobState::kRunning, JobState::kSucceeded, JobState::kFailed,
                     JobState::kCancelled}) {
    EXPECT_EQ(JobStateFromString(ToString(s)), s);
  }
  EXPECT_FALSE(JobStateFromString("done"));
  EXPECT_TRUE(IsFinal(JobState::kCancelled));
  EXPECT_FALSE(IsFinal(JobState::kRunning));
}

}  // namespace
}  // namespace springtune::server
