// The driver registry without sockets (a fake DriverLink): registration and duplicate names,
// dispatch of a succeeded job (404 unknown driver, 409 busy), the message flow to the stored
// execution (accepted → running, telemetry stored up to the cap, report → completed with the
// predictions; refused; failed), a disconnect or missed heartbeats mid-run → aborted, and the
// driver list.
#include "springtune/server/driver_hub.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "test_driver.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;
using test_support::TwoJointHello;
namespace driver = proto::driver;

class FakeLink : public DriverLink {
 public:
  void Send(std::string text) override { sent.push_back(std::move(text)); }
  void Close(const std::string& reason) override { closed = reason; }
  std::vector<std::string> sent;
  std::string closed;
};

class DriverHubTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-hub-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = OpenSqliteJobStore(dir_ + "/jobs.db");
    std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j1.json");
    std::stringstream text;
    text << in.rdbuf();
    const auto parsed = proto::ParseTask(text.str());
    ASSERT_TRUE(parsed.ok());
    const auto solved = proto::SolveTask(*parsed.task, nullptr);
    ASSERT_TRUE(solved.result);
    job_id_ = store_->Submit(text.str(), "", {}).job.id;
    store_->ClaimNext();
    store_->Finish(job_id_, JobState::kSucceeded, solved.result->dump(), "",
                   proto::ListFieldsOf(*solved.result));
    predicted_ = (*solved.result)["indices"];
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  JobRecord Job() { return *store_->Get(job_id_); }

  std::string dir_, job_id_;
  json predicted_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(DriverHubTest, ADuplicateNameIsRejectedAndTheListShowsTheDriver) {
  DriverHub hub(*store_, {});
  auto a = std::make_shared<FakeLink>();
  EXPECT_FALSE(hub.Register(TwoJointHello("arm-1"), a));
  const auto again = hub.Register(TwoJointHello("arm-1"), std::make_shared<FakeLink>());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->code, "duplicate_name");
  const json list = hub.List();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["name"], "arm-1");
  EXPECT_EQ(list[0]["joints"], 2);
  EXPECT_EQ(list[0]["state"], "idle");
  hub.Unregister("arm-1", a.get(), "closed");
  EXPECT_EQ(hub.size(), 0u);
}

TEST_F(DriverHubTest, ADispatchRunsToACompletedExecutionWithMeasuredAndPredicted) {
  DriverHub hub(*store_, {});
  auto link = std::make_shared<FakeLink>();
  hub.Register(TwoJointHello("arm-1"), link);
  EXPECT_EQ(hub.Dispatch(Job(), "nobody", 3).result, DispatchResult::kUnknownDriver);
  const DispatchOutcome out = hub.Dispatch(Job(), "arm-1", 3);
  ASSERT_EQ(out.result, DispatchResult::kDispatched) << out.message;
  EXPECT_EQ(hub.Dispatch(Job(), "arm-1", 3).result, DispatchResult::kBusy);
  ASSERT_EQ(link->sent.size(), 1u);
  const auto sent = driver::ParseDaemonMessage(link->sent[0]);
  ASSERT_TRUE(sent.ok());
  const auto& d = std::get<driver::Dispatch>(*sent.message);
  EXPECT_EQ(d.execution, out.execution);
  EXPECT_EQ(d.cycles, 3);
  EXPECT_EQ(store_->GetExecution(out.execution)->state, ExecutionState::kDispatched);

  hub.OnMessage("arm-1", driver::Accepted{out.execution, {0.0, 0.0}});
  EXPECT_EQ(store_->GetExecution(out.execution)->state, ExecutionState::kRunning);
  EXPECT_EQ(hub.List()[0]["state"], "running");
  driver::Telemetry t;
  t.execution = out.execution;
  t.t = {0.0, 0.01};
  t.q = t.theta = t.current = {{0.1, 0.2}, {0.3, 0.4}};
  hub.OnMessage("arm-1", t);
  hub.OnMessage("arm-1", driver::Accepted{"someone-else", {}});  // ignored: not its run
  driver::Report r;
  r.execution = out.execution;
  r.cycles = 3;
  r.measured = {{"J1", 1.0}, {"J2", 2.0}, {"JT", nullptr}};
  r.i_rms = {0.5, 0.25};
  r.tracking_error = {1e-4, 2e-4};
  hub.OnMessage("arm-1", r);
  const ExecutionRecord e = *store_->GetExecution(out.execution);
  EXPECT_EQ(e.state, ExecutionState::kCompleted);
  EXPECT_EQ(e.telemetry_samples, 2);
  EXPECT_EQ(store_->Telemetry(out.execution).size(), 1u);
  const json report = json::parse(e.report);
  EXPECT_EQ(report["measured"]["J2"], 2.0);
  EXPECT_EQ(report["predicted"], predicted_);
  EXPECT_EQ(report["i_rms"][1], 0.25);
  EXPECT_EQ(hub.List()[0]["state"], "idle");
  EXPECT_EQ(hub.Dispatch(Job(), "arm-1", 1).result, DispatchResult::kDispatched);  // free again
}

TEST_F(DriverHubTest, RefusedAndFailedRunsAreStoredWithTheirReasons) {
  DriverHub hub(*store_, {});
  auto link = std::make_shared<FakeLink>();
  hub.Register(TwoJointHello("arm-1"), link);
  const std::string refused = hub.Dispatch(Job(), "arm-1", 1).execution;
  hub.OnMessage("arm-1", driver::Refused{refused, "springs", "joint 1: 0.5 installed"});
  const ExecutionRecord r = *store_->GetExecution(refused);
  EXPECT_EQ(r.state, ExecutionState::kRefused);
  EXPECT_EQ(r.reason, "springs: joint 1: 0.5 installed");
  const std::string failed = hub.Dispatch(Job(), "arm-1", 1).execution;
  hub.OnMessage("arm-1", driver::Accepted{failed, {}});
  hub.OnMessage("arm-1", driver::Failed{failed, "emergency stop"});
  EXPECT_EQ(store_->GetExecution(failed)->state, ExecutionState::kAborted);
  EXPECT_NE(store_->GetExecution(failed)->reason.find("emergency stop"), std::string::npos);
}

TEST_F(DriverHubTest, ADisconnectMidRunAbortsTheExecution) {
  DriverHub hub(*store_, {});
  auto link = std::make_shared<FakeLink>();
  hub.Register(TwoJointHello("arm-1"), link);
  const std::string id = hub.Dispatch(Job(), "arm-1", 100).execution;
  hub.OnMessage("arm-1", driver::Accepted{id, {}});
  FakeLink stranger;
  hub.Unregister("arm-1", &stranger, "closed");  // not its connection: nothing happens
  EXPECT_EQ(hub.size(), 1u);
  hub.Unregister("arm-1", link.get(), "connection reset");
  EXPECT_EQ(store_->GetExecution(id)->state, ExecutionState::kAborted);
  EXPECT_NE(store_->GetExecution(id)->reason.find("disconnected"), std::string::npos);
}

TEST_F(DriverHubTest, MissedHeartbeatsDropTheDriverAndAbortItsRun) {
  DriverHubOptions options;
  options.heartbeat_s = 0.1;
  DriverHub hub(*store_, options);
  auto link = std::make_shared<FakeLink>();
  hub.Register(TwoJointHello("arm-1"), link);
  const std::string id = hub.Dispatch(Job(), "arm-1", 100).execution;
  for (int i = 0; i < 5; ++i) {  // alive while it beats
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    hub.OnMessage("arm-1", driver::Heartbeat{"running", id});
  }
  EXPECT_EQ(hub.size(), 1u);
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_EQ(hub.size(), 0u);
  EXPECT_EQ(link->closed, "missed heartbeats");
  EXPECT_EQ(store_->GetExecution(id)->state, ExecutionState::kAborted);
}

TEST_F(DriverHubTest, TelemetryBeyondTheCapIsNotStored) {
  DriverHubOptions options;
  options.max_telemetry_samples = 3;
  DriverHub hub(*store_, options);
  hub.Register(TwoJointHello("arm-1"), std::make_shared<FakeLink>());
  const std::string id = hub.Dispatch(Job(), "arm-1", 1).execution;
  hub.OnMessage("arm-1", driver::Accepted{id, {}});
  driver::Telemetry t;
  t.execution = id;
  t.t = {0.0, 0.01};
  t.q = t.theta = t.current = {{0.1, 0.2}, {0.3, 0.4}};
  hub.OnMessage("arm-1", t);
  hub.OnMessage("arm-1", t);  // would make 4 > 3
  EXPECT_EQ(store_->GetExecution(id)->telemetry_samples, 2);
  EXPECT_EQ(store_->Telemetry(id).size(), 1u);
}

}  // namespace
}  // namespace springtune::server
