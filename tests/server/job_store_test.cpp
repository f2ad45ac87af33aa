// The SQLite job store: the state machine, idempotent submits, FIFO claims, paging, recovery
// after a crash (a reopened file keeps every accepted job), and concurrent use.
#include "springtune/server/job_store.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

namespace springtune::server {
namespace {

namespace fs = std::filesystem;

class JobStoreTest : public ::testing::Test {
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

TEST_F(JobStoreTest, AJobGoesFromQueuedToSucceeded) {
  auto store = OpenSqliteJobStore(path_);
  const SubmitOutcome s = store->Submit(R"({"index": "J2"})", "");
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
  EXPECT_TRUE(store->Finish(s.job.id, JobState::kSucceeded, R"({"stiffness": [0.2]})", ""));
  const auto done = store->Get(s.job.id);
  ASSERT_TRUE(done);
  EXPECT_EQ(done->state, JobState::kSucceeded);
  EXPECT_EQ(done->result, R"({"stiffness": [0.2]})");
  EXPECT_EQ(done->progress, R"({"iteration": 3})");
  EXPECT_EQ(done->task, R"({"index": "J2"})");
  EXPECT_GE(done->finished_ms, done->started_ms);
  // A final job takes no more progress, outcome or cancellation.
  EXPECT_FALSE(store->UpdateProgress(s.job.id, "{}"));
  EXPECT_FALSE(store->Finish(s.job.id, JobState::kFailed, "", "{}"));
  EXPECT_FALSE(store->Cancel(s.job.id));
  EXPECT_FALSE(store->Get("no-such-job"));
}

TEST_F(JobStoreTest, CancelStopsQueuedAndRunningJobsAndDropsALateOutcome) {
  auto store = OpenSqliteJobStore(path_);
  const std::string a = store->Submit("{}", "").job.id;
  const std::string b = store->Submit("{}", "").job.id;
  EXPECT_TRUE(store->Cancel(b));  // queued
  const auto running = store->ClaimNext();
  ASSERT_TRUE(running);
  EXPECT_EQ(running->id, a);
  EXPECT_FALSE(store->ClaimNext());                                // b was cancelled, not claimable
  EXPECT_TRUE(store->Cancel(a));                                   // running
  EXPECT_FALSE(store->Finish(a, JobState::kSucceeded, "{}", ""));  // the worker was too late
  EXPECT_EQ(store->Get(a)->state, JobState::kCancelled);
  EXPECT_EQ(store->Count(JobState::kCancelled), 2);
}

TEST_F(JobStoreTest, AnIdempotencyKeyReturnsTheSameJob) {
  auto store = OpenSqliteJobStore(path_);
  const SubmitOutcome first = store->Submit(R"({"a": 1})", "key-1");
  const SubmitOutcome again = store->Submit(R"({"a": 1})", "key-1");
  EXPECT_FALSE(first.existed);
  EXPECT_TRUE(again.existed);
  EXPECT_EQ(again.job.id, first.job.id);
  EXPECT_NE(store->Submit(R"({"a": 1})", "key-2").job.id, first.job.id);
  EXPECT_NE(store->Submit(R"({"a": 1})", "").job.id, store->Submit(R"({"a": 1})", "").job.id);
  EXPECT_EQ(store->Count(JobState::kQueued), 4);
}

TEST_F(JobStoreTest, ClaimsAreFirstInFirstOutAndListsNewestFirstInPages) {
  auto store = OpenSqliteJobStore(path_);
  std::vector<std::string> ids;
  for (int i = 0; i < 7; ++i) ids.push_back(store->Submit("{}", "").job.id);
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

TEST_F(JobStoreTest, AReopenedStoreKeepsEveryJobAndRequeuesTheInterruptedOnes) {
  std::string done, interrupted, queued, worn_out;
  {
    auto store = OpenSqliteJobStore(path_);
    done = store->Submit("{}", "").job.id;
    interrupted = store->Submit("{}", "").job.id;
    worn_out = store->Submit("{}", "").job.id;
    queued = store->Submit("{}", "").job.id;
    store->ClaimNext();
    store->Finish(done, JobState::kSucceeded, R"({"ok": true})", "");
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

TEST_F(JobStoreTest, ConcurrentSubmitsAndClaimsLoseNothingAndClaimEachJobOnce) {
  auto store = OpenSqliteJobStore(path_);
  constexpr int kThreads = 4, kEach = 50;
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < kEach; ++i) store->Submit("{}", "");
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

TEST_F(JobStoreTest, ARequeuedJobRunsAgainWithoutCountingTheStoppedAttempt) {
  auto store = OpenSqliteJobStore(path_);
  const std::string id = store->Submit("{}", "").job.id;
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

TEST_F(JobStoreTest, ExecutionsGoFromDispatchedToAFinalStateAndSurviveAReopen) {
  std::string done, running;
  {
    auto store = OpenSqliteJobStore(path_);
    const std::string job = store->Submit("{}", "").job.id;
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
  auto store = OpenSqliteJobStore(path_);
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

TEST_F(JobStoreTest, AnUnwritablePathIsAClearError) {
  EXPECT_THROW(OpenSqliteJobStore("/proc/springtune/jobs.db"), std::runtime_error);
}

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
