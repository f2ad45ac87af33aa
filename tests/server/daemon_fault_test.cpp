// Fault tests of the real daemon (issue 18, "Fault tests"): springtuned killed with SIGKILL at
// random points while a client submits without pause, and a store that cannot write (a full
// disk) when a job is submitted and when a worker claims one. What must hold: every job the
// daemon accepted exists exactly once and runs to completion once; a refused write is a clear
// error naming the store; nothing is lost and the daemon works again once space comes back.
// The full disk is FillDisk of daemon_fixture.hpp, as in daemon_test.cpp's test of the outcome.
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "daemon_client.hpp"
#include "daemon_fixture.hpp"
#include "daemon_process.hpp"
#include "springtune/client/client.hpp"

namespace springtune {
namespace {

using springtune::testing::Connect;
using springtune::testing::CountOccurrences;
using springtune::testing::Example;
using springtune::testing::SlowTask;
using springtune::testing::WaitFinished;
using springtune::testing::WaitForHealth;
using springtune::testing::WaitForProgress;
using Clock = std::chrono::steady_clock;

// The fixture (daemon_fixture.hpp) under this file's name for its tests.
class DaemonFaultTest : public springtune::testing::DaemonFixture {};

// The submitting client of the kill test: it submits one task after the other, each with a key
// of its own, and retries a key until a 202 answers it, across restarts (the daemon's URL
// changes with every start: the killer hands over the new one).
class Submitter {
 public:
  explicit Submitter(std::string task) : task_(std::move(task)) {}

  void Retarget(const std::string& url) {
    std::lock_guard<std::mutex> lock(mutex_);
    url_ = url;
  }
  void Run() {
    std::string url;
    std::optional<client::Client> c;
    bool pending = false;  // a key sent and not yet answered with a 202
    int next = 0;
    while (pending || !stop_) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (url_ != url) {
          url = url_;
          c.reset();
          if (!url.empty()) c.emplace(Connect(url));
        }
      }
      if (!c) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        continue;
      }
      const std::string key = "fault-" + std::to_string(next);
      pending = true;
      const auto s = c->Submit(task_, key);
      if (!s) {
        ++failed_;
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
        continue;
      }
      pending = false;
      std::lock_guard<std::mutex> lock(mutex_);
      accepted_[key] = s->id;
      ++next;
      // About 30 jobs a second: the one worker keeps up, so the queue stays short.
      std::this_thread::sleep_for(std::chrono::milliseconds(30));
    }
  }
  void Stop() { stop_ = true; }
  std::map<std::string, std::string> accepted() {
    std::lock_guard<std::mutex> lock(mutex_);
    return accepted_;
  }
  int failed() const { return failed_; }

 private:
  const std::string task_;
  std::mutex mutex_;
  std::string url_;
  std::map<std::string, std::string> accepted_;  // key -> job id
  std::atomic<bool> stop_{false};
  std::atomic<int> failed_{0};
};

// Issue 18 "Fault tests": 24 kills at random points (a fixed seed) of a daemon that takes a
// submit every 30 ms and solves them on one worker.
TEST_F(DaemonFaultTest, KillsAtRandomPointsUnderASubmitLoadLoseNoJobAndRunNoneTwice) {
  const std::string task = Example("table2_sea_j2.json");  // a stiffness-only task: ~ms solves
  const std::vector<std::string> args = {"--workers", "1", "--max-attempts", "100"};
  const auto t0 = Clock::now();
  Submitter submitter(task);
  std::thread client([&] { submitter.Run(); });
  std::mt19937 random(18);
  std::uniform_int_distribution<int> delay_ms(0, 600);
  constexpr int kCycles = 24;
  for (int cycle = 0; cycle < kCycles; ++cycle) {
    submitter.Retarget(Start(args));
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    daemon_->Kill(SIGKILL);
    submitter.Retarget("");
  }
  // The last start is not killed: the client has its pending key answered, and every job ends.
  const std::string url = Start(args);
  submitter.Retarget(url);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  submitter.Stop();
  client.join();
  const std::map<std::string, std::string> accepted = submitter.accepted();
  ASSERT_GT(accepted.size(), 100u);

  auto c = Connect(url);
  std::set<std::string> ids;
  for (const auto& [key, id] : accepted) ids.insert(id);
  EXPECT_EQ(ids.size(), accepted.size()) << "two keys got one job";
  std::set<std::string> stored;
  for (std::string before;;) {
    const auto page = c.List(1000, before);
    ASSERT_TRUE(page) << page.error().message;
    for (const auto& j : page->jobs) stored.insert(j.id);
    if (page->jobs.size() < 1000) break;
    before = page->jobs.back().id;
  }
  int lost = 0, duplicated = 0, rerun = 0, completed_twice = 0;
  for (const std::string& id : ids) lost += stored.count(id) == 0 ? 1 : 0;
  for (const std::string& id : stored) duplicated += ids.count(id) == 0 ? 1 : 0;
  EXPECT_EQ(lost, 0);
  EXPECT_EQ(duplicated, 0) << "jobs stored that no key was answered with";
  // A retry of any key, now, is its job.
  for (const auto& [key, id] : accepted) {
    const auto again = c.Submit(task, key);
    ASSERT_TRUE(again) << key << ": " << again.error().message;
    EXPECT_EQ(again->id, id) << key;
  }
  EXPECT_EQ(c.List(1000)->jobs.size(), accepted.size());
  for (const std::string& id : ids) {
    const auto done = WaitFinished(c, id, std::chrono::seconds(30));
    ASSERT_EQ(done.status, "succeeded") << done.document.dump();
    rerun += done.document.at("attempts").get<int>() > 1 ? 1 : 0;
  }
  // The log of every start, appended: a recorded success is logged once, never twice.
  const std::string log = daemon_->Log();
  for (const std::string& id : ids) {
    const int n = CountOccurrences(log, "job " + id + " succeeded");
    EXPECT_LE(n, 1) << id;
    completed_twice += n > 1 ? 1 : 0;
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "fault figure: %d kill -9 cycles, %zu jobs accepted, %d lost, %d duplicated, %d "
      "completed twice, %d re-run after a kill, %d submits retried, %.1f s\n",
      kCycles, accepted.size(), lost, duplicated, completed_twice, rerun, submitter.failed(),
      seconds);
  EXPECT_LT(seconds, 90.0);
}

// Issue 18 "Fault tests", a full disk at submit: 503 `store_failing` (as /healthz says, not a
// 500 `internal`) naming the store, the jobs accepted before kept, and submits accepted again
// once space comes back.
TEST_F(DaemonFaultTest, AFullDiskAtSubmitIsAClearErrorAndLosesNothingAccepted) {
  auto c = Connect(Start({"--workers", "0"}));
  const std::string task = Example("table2_sea_j2.json");
  std::vector<std::string> ids;
  ids.reserve(4);
  for (int i = 0; i < 3; ++i) ids.push_back(c.Submit(task)->id);
  FillDisk();
  const auto refused = c.Submit(task);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().http_status, 503) << refused.error().message;
  EXPECT_EQ(refused.error().code, "store_failing") << refused.error().message;
  EXPECT_NE(refused.error().message.find("job store"), std::string::npos)
      << refused.error().message;
  const auto keyed = c.Submit(task, "full-disk-1");
  ASSERT_FALSE(keyed);
  EXPECT_EQ(keyed.error().http_status, 503) << keyed.error().message;
  EXPECT_EQ(keyed.error().code, "store_failing") << keyed.error().message;
  ASSERT_EQ(c.List()->jobs.size(), 3u);  // reads still served
  FreeDisk();
  const auto keyed_again = c.Submit(task, "full-disk-1");
  ASSERT_TRUE(keyed_again) << keyed_again.error().message;
  ids.push_back(keyed_again->id);
  daemon_->Kill(SIGKILL);  // what was accepted is on the disk
  c = Connect(Start({"--workers", "1"}));
  ASSERT_EQ(c.List()->jobs.size(), 4u);
  for (const std::string& id : ids) EXPECT_EQ(WaitFinished(c, id).status, "succeeded");
}

// Issue 18 "Fault tests", a full disk at claim: the worker cannot take the job, /healthz says
// so, the job stays queued with no attempt spent; with space back it runs once and succeeds.
TEST_F(DaemonFaultTest, AFullDiskAtClaimLeavesTheJobQueuedUntilSpaceComesBack) {
  auto c = Connect(Start({"--workers", "1"}));
  const std::string busy = c.Submit(SlowTask(1.5))->id;  // holds the one worker
  ASSERT_TRUE(WaitForProgress(c, busy));
  const std::string id = c.Submit(Example("table2_sea_j2.json"))->id;
  FillDisk();
  // The solve ends at its time limit; its outcome and the next claim cannot be written.
  const auto failing = WaitForHealth(c, "store_failing");
  ASSERT_TRUE(failing);
  EXPECT_EQ(failing->http_status, 503) << failing->document.dump();
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));  // the outcome's retries, claims
  // (Its log is on the full disk too: the metrics say it.)
  EXPECT_NE(c.Metrics()->find("springtune_store_up 0"), std::string::npos);
  const auto waiting = c.GetJob(id);
  ASSERT_TRUE(waiting);
  EXPECT_EQ(waiting->at("status"), "queued");
  EXPECT_EQ(waiting->at("attempts"), 0);
  FreeDisk();
  const auto done = WaitFinished(c, id, std::chrono::seconds(10));
  EXPECT_EQ(done.status, "succeeded") << done.document.dump();
  EXPECT_EQ(done.document.at("attempts"), 1);
  EXPECT_EQ(WaitFinished(c, busy, std::chrono::seconds(10)).error["code"], "store_failed");
  const auto back = WaitForHealth(c, "ok");
  EXPECT_TRUE(back && back->ok()) << (back ? back->document.dump() : "");
}

}  // namespace
}  // namespace springtune
