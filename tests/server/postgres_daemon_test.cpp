// Two real springtuned processes on one throwaway PostgreSQL server (issue 7), driven through
// the client library over loopback: 100 jobs submitted to both are each solved exactly once and
// visible from both; a daemon killed with SIGKILL mid-solve has its job finished by the other
// once its lease runs out; a cancel through one daemon stops the solve running on the other;
// a restart of the database mid-run loses no job; and --store refuses what is not PostgreSQL and
// never prints a password.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "daemon_client.hpp"
#include "daemon_process.hpp"
#include "postgres_cluster.hpp"
#include "springtune/client/client.hpp"

namespace springtune {
namespace {

using nlohmann::json;
using springtune::testing::Connect;
using springtune::testing::DaemonProcess;
using springtune::testing::Example;
using springtune::testing::MakeTempDir;
using springtune::testing::SlowTask;
using springtune::testing::WaitFinished;
using springtune::testing::WaitForHealth;
using springtune::testing::WaitForProgress;
using Clock = std::chrono::steady_clock;

// How many times a daemon's log says it started `id`.
int Starts(const std::string& log, const std::string& id) {
  int n = 0;
  const std::string line = "job " + id + " running";
  for (auto at = log.find(line); at != std::string::npos; at = log.find(line, at + 1)) ++n;
  return n;
}

class PostgresDaemonTest : public ::testing::Test {
 protected:
  void SetUp() override {
    try {
      store_ = springtune::testing::SharedPostgresCluster().CreateDatabase();
    } catch (const std::exception& e) {
      FAIL() << e.what();
    }
  }
  void TearDown() override {
    for (auto& d : daemons_) {
      if (HasFailure()) std::cerr << "--- springtuned " << d->data() << " ---\n" << d->Log();
      d.reset();
    }
    for (const auto& dir : dirs_) std::filesystem::remove_all(dir);
  }
  // Starts one more daemon on the test's database; returns its index.
  std::size_t Start(const std::string& workers, const std::string& lease = "2") {
    dirs_.push_back(MakeTempDir("pgdaemon"));
    daemons_.push_back(std::make_unique<DaemonProcess>(dirs_.back()));
    daemons_.back()->Start({"--store", store_, "--workers", workers, "--lease", lease});
    return daemons_.size() - 1;
  }
  DaemonProcess& daemon(std::size_t i) { return *daemons_[i]; }

  std::string store_;
  std::vector<std::string> dirs_;
  std::vector<std::unique_ptr<DaemonProcess>> daemons_;
};

TEST_F(PostgresDaemonTest, TwoDaemonsSolveAHundredJobsEachExactlyOnce) {
  const std::size_t a = Start("1"), b = Start("1");
  auto ca = Connect(daemon(a).url());
  auto cb = Connect(daemon(b).url());
  const std::string task = Example("table2_sea_j2.json");
  std::vector<std::string> ids;
  for (int i = 0; i < 100; ++i) {
    const auto s = (i % 2 == 0 ? ca : cb).Submit(task);
    ASSERT_TRUE(s) << s.error().message;
    ids.push_back(s->id);
  }
  for (const std::string& id : ids) {
    const auto done = WaitFinished(ca, id, std::chrono::seconds(60));
    ASSERT_EQ(done.status, "succeeded") << done.document.dump();
    const auto there = cb.Result(id);  // the same outcome through the other daemon
    ASSERT_TRUE(there);
    EXPECT_EQ(there->status, "succeeded");
    EXPECT_EQ(there->result, done.result);
    EXPECT_EQ(cb.GetJob(id)->at("attempts"), 1);
  }
  const std::string log_a = daemon(a).Log(), log_b = daemon(b).Log();
  int on_a = 0, on_b = 0;
  for (const std::string& id : ids) {
    const int sa = Starts(log_a, id), sb = Starts(log_b, id);
    EXPECT_EQ(sa + sb, 1) << id;
    on_a += sa;
    on_b += sb;
  }
  EXPECT_GT(on_a, 0);  // both daemons took from the one queue
  EXPECT_GT(on_b, 0);
  EXPECT_EQ(static_cast<std::size_t>(cb.List(200)->jobs.size()), ids.size());
}

TEST_F(PostgresDaemonTest, ADaemonKilledMidSolveHasItsJobFinishedByTheOther) {
  const std::size_t a = Start("1");
  auto ca = Connect(daemon(a).url());
  const std::string id = ca.Submit(SlowTask(3))->id;
  ASSERT_TRUE(WaitForProgress(ca, id));
  const std::size_t b = Start("1");  // only now, so that the job surely runs on a
  daemon(a).Kill(SIGKILL);
  auto cb = Connect(daemon(b).url());
  const auto t0 = Clock::now();
  const auto done = WaitFinished(cb, id, std::chrono::seconds(60));
  EXPECT_EQ(done.status, "succeeded") << done.document.dump();
  EXPECT_EQ(cb.GetJob(id)->at("attempts"), 2);
  EXPECT_EQ(Starts(daemon(b).Log(), id), 1);
  // The lease (2 s), a claim poll (1 s) and the 3 s solve, with room for a loaded machine.
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 20.0);
}

TEST_F(PostgresDaemonTest, ACancelThroughOneDaemonStopsTheSolveOnTheOther) {
  const std::size_t a = Start("0"), b = Start("1");  // b solves, a only serves
  auto ca = Connect(daemon(a).url());
  auto cb = Connect(daemon(b).url());
  const std::string slow = ca.Submit(SlowTask(60))->id;
  ASSERT_TRUE(WaitForProgress(cb, slow));  // progress events are b's: it runs there
  const auto cancelled = ca.Cancel(slow);
  ASSERT_TRUE(cancelled) << cancelled.error().message;
  EXPECT_EQ(cancelled->status, "cancelled");
  // b's one worker is free again within about a second: the next job runs there.
  const auto t0 = Clock::now();
  const std::string quick = ca.Submit(Example("table2_sea_j2.json"))->id;
  EXPECT_EQ(WaitFinished(ca, quick, std::chrono::seconds(60)).status, "succeeded");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 5.0);
  EXPECT_EQ(cb.Result(slow)->status, "cancelled");
  EXPECT_NE(daemon(b).Log().find("job " + slow + " cancelled through another daemon"),
            std::string::npos);
}

TEST_F(PostgresDaemonTest, AJobSolvedByTheOtherDaemonIsFollowedToItsEndThroughThisOne) {
  const std::size_t a = Start("0");  // a only serves
  Start("1");                        // the other daemon solves
  auto ca = Connect(daemon(a).url());
  const std::string id = ca.Submit(SlowTask(3))->id;
  std::vector<std::string> states;
  int progress = 0;
  // a hears nothing of the other's solve: what it streams comes from the store, polled once a
  // second.
  const auto w = ca.Watch(id, [&](const std::string& event, const json& data) {
    if (event == "state") states.push_back(data["status"]);
    if (event == "progress") ++progress;
    return true;
  });
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_TRUE(w->finished());
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), "succeeded");
  EXPECT_GE(progress, 1);  // b stores its progress every 250 ms: a 3 s solve shows some
  EXPECT_EQ(std::set<std::string>(states.begin(), states.end()).size(), states.size())
      << "a state came twice";
}

// Issue 18 "Fault tests": the database goes down (as on a crash: every connection breaks) and
// comes back while two daemons solve and a third serves. All say store_failing meanwhile,
// reconnect, and every job ends succeeded, solved once. The lease (10 s) outlasts the outage: no
// job changes hands.
TEST_F(PostgresDaemonTest, ADatabaseRestartMidRunLosesNoJobAndEveryDaemonReconnects) {
  const std::size_t a = Start("1", "10"), b = Start("1", "10");
  const std::size_t serving = Start("0", "10");  // writes nothing: only its reads fail
  auto ca = Connect(daemon(a).url());
  auto cb = Connect(daemon(b).url());
  auto cs = Connect(daemon(serving).url());
  std::vector<std::string> ids;
  ids.reserve(20);
  for (int i = 0; i < 2; ++i) ids.push_back((i == 0 ? ca : cb).Submit(SlowTask(5))->id);
  for (int i = 0; i < 18; ++i) {
    const auto s = (i % 2 == 0 ? ca : cb).Submit(Example("table2_sea_j2.json"));
    ASSERT_TRUE(s) << s.error().message;
    ids.push_back(s->id);
  }
  ASSERT_TRUE(WaitForProgress(ca, ids[0]));
  auto& cluster = springtune::testing::SharedPostgresCluster();
  const auto t0 = Clock::now();
  cluster.Stop();
  for (client::Client* c : {&ca, &cb, &cs}) {
    const auto failing = WaitForHealth(*c, "store_failing");
    EXPECT_TRUE(failing && failing->http_status == 503)
        << (failing ? failing->document.dump() : "");
  }
  cluster.Start();
  const double outage = std::chrono::duration<double>(Clock::now() - t0).count();
  for (const std::string& id : ids) {
    const auto done = WaitFinished(ca, id, std::chrono::seconds(60));
    EXPECT_EQ(done.status, "succeeded") << done.document.dump();
  }
  for (client::Client* c : {&ca, &cb, &cs}) {
    const auto back = WaitForHealth(*c, "ok");
    EXPECT_TRUE(back && back->ok()) << (back ? back->document.dump() : "");
  }
  const std::string log_a = daemon(a).Log(), log_b = daemon(b).Log();
  int twice = 0, lost = 0;
  for (const std::string& id : ids) {
    const auto job = cb.GetJob(id);
    if (!job) {
      ++lost;
      continue;
    }
    EXPECT_EQ(job->at("attempts"), 1) << id;
    const int starts = Starts(log_a, id) + Starts(log_b, id);
    EXPECT_EQ(starts, 1) << id;
    twice += starts > 1 ? 1 : 0;
  }
  EXPECT_EQ(static_cast<std::size_t>(cb.List(200)->jobs.size()), ids.size());
  EXPECT_EQ(lost, 0);
  std::printf(
      "fault figure: database down %.1f s under 3 daemons, %zu jobs, %d lost, %d run "
      "twice\n",
      outage, ids.size(), lost, twice);
}

// No server needed: neither URL gets as far as a working connection.
TEST(PostgresDaemonFlags, TheStoreFlagRefusesOtherUrlsAndNeverPrintsThePassword) {
  const std::string data = MakeTempDir("pgflags");
  const auto run = [&](const std::string& store) {
    const std::string command = std::string(SPRINGTUNED) + " --listen 127.0.0.1:0 --data " + data +
                                " --store '" + store + "' 2>&1";
    FILE* pipe = popen(command.c_str(), "r");
    std::string out;
    char buffer[4096];
    while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
    EXPECT_EQ(WEXITSTATUS(pclose(pipe)), 2) << out;
    return out;
  };
  const std::string mysql = run("mysql://lab:hunter2@db/jobs");
  EXPECT_NE(mysql.find("postgres://"), std::string::npos) << mysql;
  EXPECT_EQ(mysql.find("hunter2"), std::string::npos) << mysql;
  const std::string unreachable = run("postgres://lab:hunter2@127.0.0.1:1/jobs");
  EXPECT_NE(unreachable.find("lab:***@127.0.0.1:1"), std::string::npos) << unreachable;
  EXPECT_EQ(unreachable.find("hunter2"), std::string::npos) << unreachable;
  std::filesystem::remove_all(data);
}

}  // namespace
}  // namespace springtune
