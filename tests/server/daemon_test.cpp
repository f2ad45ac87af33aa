// Integration tests of the real daemon: springtuned started on 127.0.0.1:0 with its own store,
// driven through the real client library over loopback. Results equal `springtune solve`'s;
// errors carry their codes and paths; tokens and roles; the queue cap; idempotent submits;
// cancel of a running optimize; the SSE stream; kill -9 of the daemon and of a worker; SIGTERM;
// and 50 jobs at once on 2 workers.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "daemon_client.hpp"
#include "daemon_fixture.hpp"
#include "daemon_process.hpp"
#include "springtune/client/client.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"

namespace springtune {
namespace {

using nlohmann::json;
using springtune::testing::Connect;
using springtune::testing::Example;
using springtune::testing::SlowTask;
using springtune::testing::WaitFinished;
using springtune::testing::WaitForProgress;
using Clock = std::chrono::steady_clock;

// The result without the wall-clock fields, which differ from run to run.
json WithoutTimes(json result) {
  if (result.contains("solver") && result["solver"].is_object()) {
    result["solver"].erase("time_ms");
    result["solver"].erase("optimizer_time_ms");
  }
  return result;
}

json SolveInProcess(const std::string& task) {
  const auto parsed = proto::ParseTask(task);
  EXPECT_TRUE(parsed.ok());
  const auto outcome = proto::SolveTask(*parsed.task, nullptr);
  EXPECT_TRUE(outcome.result.has_value());
  return outcome.result ? WithoutTimes(*outcome.result) : json();
}

json SolveWithCli(const std::string& example) {
  const std::string command =
      std::string(SPRINGTUNE_CLI) + " solve " + SPRINGTUNE_SOURCE_DIR + "/examples/" + example;
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  char buffer[65536];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  EXPECT_EQ(pclose(pipe), 0) << command;
  return WithoutTimes(json::parse(out));
}

// The fixture (daemon_fixture.hpp) under this file's name for its tests.
class DaemonTest : public springtune::testing::DaemonFixture {};

TEST_F(DaemonTest, EachTrajectoryKindGivesTheResultOfSpringtuneSolve) {
  auto c = Connect(Start({"--workers", "2"}));
  const std::vector<std::string> examples = {"table2_sea_j2.json", "samples_measured.json",
                                             "pea_vertical.json", "table3_sea_j2_optimize.json"};
  std::map<std::string, std::string> ids;
  for (const auto& name : examples) {
    const auto submitted = c.Submit(Example(name));
    ASSERT_TRUE(submitted) << name << ": " << submitted.error().message;
    EXPECT_EQ(submitted->status, "queued");
    ids[name] = submitted->id;
  }
  for (const auto& name : examples) {
    const auto done = WaitFinished(c, ids[name]);
    ASSERT_EQ(done.status, "succeeded") << name << ": " << done.document.dump();
    EXPECT_EQ(WithoutTimes(done.result), SolveWithCli(name)) << name;
    EXPECT_GT(done.document["finished_ms"].get<std::int64_t>(), 0);
  }
}

TEST_F(DaemonTest, AnInvalidTaskIs400WithItsPathAndIsNotStored) {
  auto c = Connect(Start({"--workers", "0"}));
  json task = json::parse(Example("table2_sea_j2.json"));
  task["actuator"]["joints"][1]["stiffness"]["min"] = -1.0;
  const auto bad = c.Submit(task.dump());
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().http_status, 400);
  EXPECT_EQ(bad.error().code, "invalid_value");
  EXPECT_EQ(bad.error().path, "/actuator/joints/1/stiffness/min");
  const auto not_json = c.Submit("{\"robot\": ");
  ASSERT_FALSE(not_json);
  EXPECT_EQ(not_json.error().http_status, 400);
  EXPECT_EQ(c.List()->jobs.size(), 0u);
}

TEST_F(DaemonTest, UnknownJobsAre404) {
  auto c = Connect(Start({"--workers", "0"}));
  const auto missing = c.GetJob("0123456789abcdef0123456789abcdef");
  ASSERT_FALSE(missing);
  EXPECT_EQ(missing.error().http_status, 404);
  EXPECT_EQ(missing.error().code, "not_found");
  EXPECT_EQ(c.Cancel("nope").error().http_status, 404);
  EXPECT_EQ(
      c.Watch("nope", [](const std::string&, const json&) { return true; }).error().http_status,
      404);
}

TEST_F(DaemonTest, ABodyOverTheLimitIs413AndTheConnectionServesOn) {
  auto c = Connect(Start({"--workers", "0"}));
  json task = json::parse(Example("table2_sea_j2.json"));
  task["name"] = std::string(1100 * 1024, 'x');
  const auto big = c.Submit(task.dump());
  ASSERT_FALSE(big);
  EXPECT_EQ(big.error().http_status, 413);
  EXPECT_EQ(big.error().code, "payload_too_large");
  EXPECT_TRUE(c.Health());  // the client reconnects after the daemon closed that connection
  EXPECT_EQ(c.List()->jobs.size(), 0u);
}

TEST_F(DaemonTest, TokensAndRolesGive401And403) {
  const std::string tokens = data_ + "/tokens";
  std::ofstream(tokens) << "# lab tokens\nsub-7f3a submit\nread-99c1 read\n";
  const std::string url = Start({"--workers", "0", "--tokens", tokens});
  auto anonymous = Connect(url);
  const auto no_token = anonymous.List();
  ASSERT_FALSE(no_token);
  EXPECT_EQ(no_token.error().http_status, 401);
  EXPECT_EQ(no_token.error().code, "unauthorized");
  EXPECT_TRUE(anonymous.Health());  // probes need no token
  EXPECT_EQ(Connect(url, "wrong").List().error().http_status, 401);
  auto reader = Connect(url, "read-99c1");
  const auto forbidden = reader.Submit(Example("table2_sea_j2.json"));
  ASSERT_FALSE(forbidden);
  EXPECT_EQ(forbidden.error().http_status, 403);
  EXPECT_EQ(forbidden.error().code, "forbidden");
  auto submitter = Connect(url, "sub-7f3a");
  const auto ok = submitter.Submit(Example("table2_sea_j2.json"));
  ASSERT_TRUE(ok) << ok.error().message;
  EXPECT_TRUE(reader.GetJob(ok->id));
  EXPECT_EQ(reader.Cancel(ok->id).error().http_status, 403);
}

TEST_F(DaemonTest, AnOpenDaemonRefusesToBindBeyondLoopback) {
  const std::string command =
      std::string(SPRINGTUNED) + " --listen 0.0.0.0:0 --data " + data_ + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  char buffer[4096] = {};
  const std::size_t n = std::fread(buffer, 1, sizeof buffer - 1, pipe);
  const int status = pclose(pipe);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(std::string(buffer, n).find("without --tokens"), std::string::npos) << buffer;
}

TEST_F(DaemonTest, AFullQueueIs429WithRetryAfter) {
  auto c = Connect(Start({"--workers", "0", "--max-queued", "2"}));
  ASSERT_TRUE(c.Submit(Example("table2_sea_j2.json")));
  ASSERT_TRUE(c.Submit(Example("table2_sea_j2.json")));
  const auto full = c.Submit(Example("table2_sea_j2.json"));
  ASSERT_FALSE(full);
  EXPECT_EQ(full.error().http_status, 429);
  EXPECT_EQ(full.error().code, "queue_full");
  EXPECT_EQ(c.List()->jobs.size(), 2u);
}

TEST_F(DaemonTest, ARetriedSubmitWithTheSameKeyIsTheSameJob) {
  auto c = Connect(Start({"--workers", "1"}));
  const auto first = c.Submit(Example("table2_sea_j2.json"), "lab-run-42");
  ASSERT_TRUE(first);
  const auto again = c.Submit(Example("table2_sea_j2.json"), "lab-run-42");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->id, first->id);
  const auto other = c.Submit(Example("table2_sea_j2.json"), "lab-run-43");
  EXPECT_NE(other->id, first->id);
  EXPECT_EQ(c.List()->jobs.size(), 2u);
  EXPECT_EQ(WaitFinished(c, first->id).status, "succeeded");
}

TEST_F(DaemonTest, CancellingARunningOptimizeFreesItsWorkerWithinASecond) {
  auto c = Connect(Start({"--workers", "1"}));
  const std::string slow = c.Submit(SlowTask(60))->id;
  ASSERT_TRUE(WaitForProgress(c, slow));
  const auto cancelled = c.Cancel(slow);
  ASSERT_TRUE(cancelled) << cancelled.error().message;
  EXPECT_EQ(cancelled->status, "cancelled");
  const auto t0 = Clock::now();
  // The one worker is free again: the next job runs at once.
  const std::string quick = c.Submit(Example("table2_sea_j2.json"))->id;
  EXPECT_EQ(WaitFinished(c, quick).status, "succeeded");
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 1.0);
  EXPECT_EQ(c.Result(slow)->status, "cancelled");
  EXPECT_EQ(c.Cancel(slow).error().http_status, 409);
}

TEST_F(DaemonTest, TheEventStreamCarriesStatesAndSolverIterations) {
  auto c = Connect(Start({"--workers", "1"}));
  const std::string id = c.Submit(SlowTask(2))->id;
  std::vector<std::string> states;
  int progress = 0;
  const auto w = c.Watch(id, [&](const std::string& event, const json& data) {
    if (event == "state") states.push_back(data["status"]);
    if (event == "progress") {
      ++progress;
      EXPECT_TRUE(data["iteration"].is_number_integer());
      EXPECT_TRUE(data["objective"].is_number());
      EXPECT_TRUE(data["infeasibility"].is_number());
    }
    return true;
  });
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_TRUE(w->finished());
  EXPECT_GT(progress, 5);
  ASSERT_FALSE(states.empty());
  EXPECT_EQ(states.back(), "succeeded");  // a time limit ends an optimize with its best trajectory
  // A stream opened on a finished job gives its final state and ends.
  std::vector<std::string> late;
  c.Watch(id, [&](const std::string& event, const json& data) {
    late.push_back(event + ":" + data["status"].get<std::string>());
    return true;
  });
  EXPECT_EQ(late, std::vector<std::string>{"state:succeeded"});
}

TEST_F(DaemonTest, TheAllJobsStreamFollowsEveryJobFromQueuedToFinal) {
  const std::string url = Start({"--workers", "1"});
  auto watcher = Connect(url);
  auto submitter = Connect(url);
  std::map<std::string, std::vector<std::string>> states;
  std::vector<std::string> ids;
  bool ready = false;
  const auto w = watcher.WatchAll([&](const std::string& event, const json& data) {
    if (event == "ready") {
      ready = true;
      // Submitted only now, on another connection: the stream must hear of them.
      ids.push_back(submitter.Submit(Example("table2_sea_j2.json"))->id);
      ids.push_back(submitter.Submit(Example("pea_vertical.json"))->id);
      return true;
    }
    if (event == "state") states[data["id"].get<std::string>()].push_back(data["status"]);
    const auto done = [&](const std::string& id) {
      return !states[id].empty() && states[id].back() == "succeeded";
    };
    return !(ids.size() == 2 && done(ids[0]) && done(ids[1]));
  });
  ASSERT_TRUE(w) << w.error().message;
  EXPECT_TRUE(ready);
  EXPECT_TRUE(w->stopped);  // the stream itself goes on
  ASSERT_EQ(ids.size(), 2u);
  const std::vector<std::string> path = {"queued", "running", "succeeded"};
  EXPECT_EQ(states[ids[0]], path);
  EXPECT_EQ(states[ids[1]], path);
  // The list tells the dashboard what each job was and what it saved.
  const auto list = submitter.List();
  ASSERT_TRUE(list) << list.error().message;
  ASSERT_EQ(list->jobs.size(), 2u);
}

TEST_F(DaemonTest, KillingTheDaemonMidSolveLosesNoAcceptedJob) {
  std::string url = Start({"--workers", "1"});
  std::vector<std::string> ids;
  {
    auto c = Connect(url);
    ids.push_back(c.Submit(SlowTask(3))->id);
    for (const char* name : {"table2_sea_j1.json", "table2_sea_j2.json", "pea_vertical.json",
                             "table3_sea_j2_optimize.json"}) {
      ids.push_back(c.Submit(Example(name))->id);
    }
    ASSERT_TRUE(WaitForProgress(c, ids[0]));
  }
  const std::vector<pid_t> workers = daemon_->Workers();
  ASSERT_EQ(workers.size(), 1u);
  daemon_->Kill(SIGKILL);
  // The worker dies with the daemon (it must not hold the port or go on solving).
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_FALSE(springtune::testing::IsAlive(workers[0]));

  auto c = Connect(Start({"--workers", "1"}));
  for (const std::string& id : ids) {
    const auto done = WaitFinished(c, id);
    EXPECT_EQ(done.status, "succeeded") << done.document.dump();
  }
  EXPECT_EQ(c.GetJob(ids[0])->at("attempts"), 2);
  EXPECT_EQ(c.GetJob(ids[1])->at("attempts"), 1);
}

// The commit settings of issue 17: only the submit is synced to the disk, the daemon's own
// writes commit with synchronous=NORMAL. A kill -9 right after a burst of 202s, and after jobs
// finished, must still lose neither a submit nor an outcome.
TEST_F(DaemonTest, KillingTheDaemonRightAfterSubmitsAndOutcomesLosesNeither) {
  std::string url = Start({"--workers", "1"});
  std::vector<std::string> finished, accepted;
  std::map<std::string, std::string> results;
  {
    auto c = Connect(url);
    for (int i = 0; i < 3; ++i) finished.push_back(c.Submit(Example("table2_sea_j2.json"))->id);
    for (const std::string& id : finished) {
      const auto done = WaitFinished(c, id);
      ASSERT_EQ(done.status, "succeeded") << done.document.dump();
      results[id] = done.document.at("result").dump();
    }
    for (int i = 0; i < 20; ++i) {
      auto submitted = c.Submit(SlowTask(30));
      ASSERT_TRUE(submitted) << submitted.error().message;
      accepted.push_back(submitted->id);
    }
  }
  daemon_->Kill(SIGKILL);  // at once after the last 202

  auto c = Connect(Start({"--workers", "0"}));
  for (const std::string& id : finished) {
    const auto job = c.GetJob(id);
    ASSERT_TRUE(job) << id << ": " << job.error().message;
    EXPECT_EQ(job->at("status"), "succeeded");
    EXPECT_EQ(job->at("result").dump(), results[id]);
  }
  for (const std::string& id : accepted) {
    const auto job = c.GetJob(id);
    ASSERT_TRUE(job) << id << ": " << job.error().message;
    EXPECT_EQ(job->at("status"), "queued");
  }
}

TEST_F(DaemonTest, AJobInterruptedTooOftenFailsWithInterrupted) {
  std::string id;
  for (int round = 0; round < 2; ++round) {
    auto c = Connect(Start({"--workers", "1", "--max-attempts", "2"}));
    if (id.empty()) id = c.Submit(SlowTask(30))->id;
    ASSERT_TRUE(WaitForProgress(c, id));
    daemon_->Kill(SIGKILL);
  }
  auto c = Connect(Start({"--workers", "1", "--max-attempts", "2"}));
  const auto done = WaitFinished(c, id);
  EXPECT_EQ(done.status, "failed");
  EXPECT_EQ(done.error["code"], "interrupted");
}

TEST_F(DaemonTest, AWorkerKilledMidSolveFailsOnlyItsJobAndIsReplaced) {
  auto c = Connect(Start({"--workers", "1"}));
  const std::string victim = c.Submit(SlowTask(30))->id;
  const std::string next = c.Submit(Example("table2_sea_j2.json"))->id;
  ASSERT_TRUE(WaitForProgress(c, victim));
  const std::vector<pid_t> workers = daemon_->Workers();
  ASSERT_EQ(workers.size(), 1u);
  kill(workers[0], SIGKILL);
  const auto failed = WaitFinished(c, victim);
  EXPECT_EQ(failed.status, "failed");
  EXPECT_EQ(failed.error["code"], "worker_crashed");
  EXPECT_NE(failed.error["message"].get<std::string>().find("signal 9"), std::string::npos);
  EXPECT_EQ(WaitFinished(c, next).status, "succeeded");
  EXPECT_NE(c.Metrics()->find("springtune_worker_restarts_total 1"), std::string::npos);
  ASSERT_EQ(daemon_->Workers().size(), 1u);
  EXPECT_NE(daemon_->Workers()[0], workers[0]);
}

TEST_F(DaemonTest, AJobPastItsTimeLimitFailsAndItsWorkerIsReplaced) {
  auto c = Connect(Start({"--workers", "1", "--job-timeout", "1"}));
  const std::string id = c.Submit(SlowTask(30))->id;
  const auto done = WaitFinished(c, id);
  EXPECT_EQ(done.status, "failed");
  EXPECT_EQ(done.error["code"], "time_limit");
  const std::string next = c.Submit(Example("table2_sea_j2.json"))->id;
  EXPECT_EQ(WaitFinished(c, next).status, "succeeded");
}

// Issue 18 item 5: the store failed to record the outcome ("database or disk is full"), the
// job stayed `running` for ever and /healthz kept saying ok. The full disk: FillDisk
// (daemon_fixture.hpp).
TEST_F(DaemonTest, AStoreThatRefusesTheOutcomeFailsTheJobOnceItTakesWritesAgain) {
  auto c = Connect(Start({"--workers", "1"}));
  const std::string id = c.Submit(SlowTask(1.5))->id;
  ASSERT_TRUE(WaitForProgress(c, id));
  FillDisk();
  // The solve ends at its time limit; its outcome cannot be stored.
  std::optional<client::HealthReport> health;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    health = c.Health().value();
    if (!health->ok()) break;
  }
  ASSERT_TRUE(health);
  EXPECT_EQ(health->http_status, 503) << health->document.dump();
  EXPECT_EQ(health->status, "store_failing");
  EXPECT_EQ(health->document["store"]["state"], "failing");
  EXPECT_FALSE(health->document["store"]["error"].get<std::string>().empty());
  EXPECT_NE(c.Metrics()->find("springtune_store_up 0"), std::string::npos);
  // Past the solve's end (1.5 s) and the retries (1.4 s): the outcome is not recorded.
  std::this_thread::sleep_for(std::chrono::milliseconds(3500));
  EXPECT_EQ(c.Result(id)->status, "running");
  // Space comes back: the job ends, failed with the reason, and the store is healthy again.
  FreeDisk();
  const auto done = WaitFinished(c, id, std::chrono::seconds(10));
  EXPECT_EQ(done.status, "failed");
  EXPECT_EQ(done.error["code"], "store_failed");
  EXPECT_NE(done.error["message"].get<std::string>().find("could not record"), std::string::npos);
  EXPECT_TRUE(c.Health()->ok());
  EXPECT_NE(c.Metrics()->find("springtune_store_up 1"), std::string::npos);
}

TEST_F(DaemonTest, SigtermLetsARunningSolveFinishWithinTheGrace) {
  std::string id;
  {
    auto c = Connect(Start({"--workers", "1", "--grace", "20"}));
    id = c.Submit(SlowTask(1.5))->id;  // ends at its own time limit, 1.5 s in
    ASSERT_TRUE(WaitForProgress(c, id));
  }
  const int status = daemon_->Terminate();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  auto c = Connect(Start({"--workers", "0"}));
  EXPECT_EQ(c.Result(id)->status, "succeeded");
}

TEST_F(DaemonTest, SigtermRequeuesWhatPassesTheGrace) {
  std::vector<std::string> ids;
  {
    auto c = Connect(Start({"--workers", "1", "--grace", "0.3"}));
    ids.push_back(c.Submit(SlowTask(30))->id);
    ids.push_back(c.Submit(Example("table2_sea_j2.json"))->id);
    ASSERT_TRUE(WaitForProgress(c, ids[0]));
  }
  const int status = daemon_->Terminate();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status;
  auto c = Connect(Start({"--workers", "0"}));
  EXPECT_EQ(c.Result(ids[0])->status, "queued");  // the solve went past the grace: requeued
  EXPECT_EQ(c.GetJob(ids[0])->at("attempts"), 0);
  EXPECT_EQ(c.Result(ids[1])->status, "queued");
}

TEST_F(DaemonTest, FiftyJobsAtOnceOnTwoWorkersAllSucceedWithTheInProcessResults) {
  const std::string url = Start({"--workers", "2"});
  const std::vector<std::string> examples = {"table2_sea_j1.json", "table2_sea_j2.json",
                                             "samples_measured.json", "pea_vertical.json",
                                             "table3_sea_j2_optimize.json"};
  std::map<std::string, json> expected;
  for (const auto& name : examples) expected[name] = SolveInProcess(Example(name));
  std::vector<std::pair<std::string, std::string>> jobs[5];  // (id, example) per thread
  std::vector<std::thread> threads;
  threads.reserve(5);
  for (int t = 0; t < 5; ++t) {
    threads.emplace_back([&, t] {
      auto c = Connect(url);
      for (int i = 0; i < 10; ++i) {
        const std::string& name = examples[static_cast<std::size_t>((t + i) % 5)];
        const auto s = c.Submit(Example(name));
        if (s) jobs[t].emplace_back(s->id, name);
      }
    });
  }
  for (auto& t : threads) t.join();
  auto c = Connect(url);
  std::set<std::string> distinct;
  for (const auto& list : jobs) {
    for (const auto& [id, name] : list) {
      distinct.insert(id);
      const auto done = WaitFinished(c, id);
      ASSERT_EQ(done.status, "succeeded") << name;
      EXPECT_EQ(WithoutTimes(done.result), expected[name]) << name;
    }
  }
  EXPECT_EQ(distinct.size(), 50u);
  const std::string metrics = *c.Metrics();
  EXPECT_NE(metrics.find("springtune_jobs{state=\"succeeded\"} 50"), std::string::npos);
  EXPECT_NE(metrics.find("springtune_solve_seconds_count 50"), std::string::npos);
}

}  // namespace
}  // namespace springtune
