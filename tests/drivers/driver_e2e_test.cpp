// The lab's loop end to end (issue 5): the real daemon, the real springtune-sim-arm connected
// over WebSocket, and the client library. A dispatched job is run by the simulated arm and
// its measured indices are within 2 % of the predicted ones; refusals (joint count, springs out
// of tolerance), an unauthorised driver, a duplicate name, a driver killed mid-run (aborted),
// and a driver that reconnects after the daemon restarts.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "daemon_with_arms.hpp"
#include "springtune/client/client.hpp"
#include "springtune/proto/task_file.hpp"

namespace springtune {
namespace {

using nlohmann::json;
using springtune::testing::DaemonProcess;
using springtune::testing::SimArmProcess;
using Clock = std::chrono::steady_clock;

using springtune::testing::ExamplePath;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class DriverE2eTest : public springtune::testing::DaemonWithArmsTest {
 protected:
  DriverE2eTest() : DaemonWithArmsTest("drivers") {}
  client::Client Connect(const std::string& token = "") {
    client::ClientOptions o;
    o.server = url_;
    o.token = token;
    return std::move(client::Client::Create(o).value());
  }
  // Waits until `name` is listed by GET /v1/drivers (or not, with present = false).
  bool WaitDriver(client::Client& c, const std::string& name, bool present = true,
                  std::chrono::seconds timeout = std::chrono::seconds(20)) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      const auto list = c.Drivers();
      bool found = false;
      if (list) {
        for (const auto& d : *list) found = found || d["name"] == name;
      }
      if (found == present) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }
  std::string SucceededJob(client::Client& c, const std::string& example) {
    const std::string id = c.Submit(ReadFile(ExamplePath(example)))->id;
    for (int i = 0; i < 1000; ++i) {
      const auto r = c.Result(id);
      if (r && r->status == "succeeded") return id;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "job " << id << " did not succeed";
    return id;
  }
  json WaitExecution(client::Client& c, const std::string& id,
                     std::chrono::seconds timeout = std::chrono::seconds(60)) {
    const auto deadline = Clock::now() + timeout;
    json doc;
    while (Clock::now() < deadline) {
      doc = *c.GetExecution(id);
      const std::string s = doc["status"];
      if (s == "completed" || s == "refused" || s == "aborted") return doc;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return doc;
  }
};

TEST_F(DriverE2eTest, ADispatchedJobIsMeasuredWithinTwoPercentOfItsPrediction) {
  url_ = daemon_->Start({"--workers", "1"});
  auto c = Connect();
  for (const char* example : {"table2_sea_j1.json", "pea_vertical.json"}) {
    const std::string name = std::string("arm-") + example[0];
    StartSimArm(name, ExamplePath(example));
    ASSERT_TRUE(WaitDriver(c, name));
    const std::string job = SucceededJob(c, example);
    const auto sent = c.Dispatch(job, name, 4);
    ASSERT_TRUE(sent) << sent.error().message;
    EXPECT_EQ((*sent)["status"], "dispatched");
    const std::string execution = (*sent)["execution"];
    const json e = WaitExecution(c, execution);
    ASSERT_EQ(e["status"], "completed") << e.dump();
    EXPECT_EQ(e["job"], job);
    const json& report = e["report"];
    for (const char* index : {"J1", "J2", "JT"}) {
      const double measured = report["measured"][index];
      const double predicted = report["predicted"][index];
      EXPECT_NEAR(measured, predicted, 0.02 * std::abs(predicted)) << example << " " << index;
    }
    EXPECT_EQ(report["i_rms"].size(), 2u);
    EXPECT_GT(e["telemetry_samples"].get<int>(), 100);
    const json telemetry = *c.Telemetry(execution);
    EXPECT_EQ(telemetry["t"].size(), e["telemetry_samples"].get<std::size_t>());
    EXPECT_EQ(telemetry["current"].size(), 2u);
    // Stored with the job.
    EXPECT_EQ((*c.GetJob(job))["executions"][0]["id"], execution);
  }
}

// A spatial robot from URDF through the whole loop: the daemon takes the task with its URDF
// inline (and refuses a file name, which only the CLI can read), and a sim arm built from the
// same URDF (its task file names the URDF file) measures what the job predicted.
TEST_F(DriverE2eTest, AUrdfRobotsJobIsMeasuredWithinTwoPercentOnASimArmOfTheSameUrdf) {
  url_ = daemon_->Start({"--workers", "1"});
  auto c = Connect();
  const std::string example = "urdf_three_dof_fourier.json";
  std::string task = ReadFile(ExamplePath(example));
  const auto refused = c.Submit(task);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().http_status, 400);
  EXPECT_EQ(refused.error().path, "/robot/urdf_file");
  ASSERT_FALSE(proto::InlineUrdfFile(&task, std::string(SPRINGTUNE_SOURCE_DIR) + "/examples"));

  StartSimArm("arm-urdf", ExamplePath(example));
  ASSERT_TRUE(WaitDriver(c, "arm-urdf"));
  const std::string job = c.Submit(task)->id;
  for (int i = 0; i < 1000 && c.Result(job)->status != "succeeded"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto result = c.Result(job);
  ASSERT_EQ(result->status, "succeeded");
  EXPECT_EQ(result->result["joint_names"], json::array({"base_yaw", "shoulder_pitch", "elbow"}));
  const auto sent = c.Dispatch(job, "arm-urdf", 3);
  ASSERT_TRUE(sent) << sent.error().message;
  const json e = WaitExecution(c, (*sent)["execution"]);
  ASSERT_EQ(e["status"], "completed") << e.dump();
  const json& report = e["report"];
  for (const char* index : {"J1", "J2", "JT"}) {
    const double measured = report["measured"][index];
    const double predicted = report["predicted"][index];
    EXPECT_NEAR(measured, predicted, 0.02 * std::abs(predicted)) << index;
  }
  EXPECT_EQ(report["i_rms"].size(), 3u);
}

TEST_F(DriverE2eTest, TheDriverRefusesAJointCountMismatchAndSpringsOutOfTolerance) {
  url_ = daemon_->Start({"--workers", "1"});
  auto c = Connect();
  StartSimArm("one-link", ExamplePath("fig3_single_joint.json"));
  StartSimArm("fixed", ExamplePath("table2_sea_j1.json"), {"--springs", "0.5,0.5"});
  ASSERT_TRUE(WaitDriver(c, "one-link"));
  ASSERT_TRUE(WaitDriver(c, "fixed"));
  const std::string job = SucceededJob(c, "table2_sea_j1.json");
  const json count =
      WaitExecution(c, (*c.Dispatch(job, "one-link", 1))["execution"].get<std::string>());
  EXPECT_EQ(count["status"], "refused");
  EXPECT_EQ(count["reason"].get<std::string>().rfind("joint_count", 0), 0u) << count.dump();
  const json springs =
      WaitExecution(c, (*c.Dispatch(job, "fixed", 1))["execution"].get<std::string>());
  EXPECT_EQ(springs["status"], "refused");
  EXPECT_EQ(springs["reason"].get<std::string>().rfind("springs", 0), 0u) << springs.dump();
  // The daemon's own refusals: an unknown driver, a job that has not succeeded.
  EXPECT_EQ(c.Dispatch(job, "nobody", 1).error().http_status, 404);
  // A job cancelled while queued behind a long solve on the only worker: a short job cancelled
  // at once could already have been solved (the worker takes ~2 ms), and then dispatched.
  const std::string busy =
      c.Submit(ReadFile(ExamplePath("jt_pick_and_place_optimize.json"))).value().id;
  const std::string queued = c.Submit(ReadFile(ExamplePath("table2_sea_j1.json"))).value().id;
  ASSERT_TRUE(c.Cancel(queued));
  EXPECT_EQ(c.Dispatch(queued, "fixed", 1).error().http_status, 409);
  c.Cancel(busy);
}

TEST_F(DriverE2eTest, AnUnauthorisedDriverAndADuplicateNameAreRefused) {
  const std::string tokens = data_ + "/tokens";
  std::ofstream(tokens) << "arm-token driver\nlab-token submit\n";
  url_ = daemon_->Start({"--workers", "1", "--tokens", tokens});
  auto c = Connect("lab-token");
  auto& wrong = StartSimArm("arm-1", ExamplePath("table2_sea_j1.json"), {"--token", "lab-token"});
  EXPECT_NE(wrong.WaitExit(std::chrono::seconds(10)), 0);
  EXPECT_NE(wrong.Log().find("403"), std::string::npos) << wrong.Log();
  StartSimArm("arm-1", ExamplePath("table2_sea_j1.json"), {"--token", "arm-token"});
  ASSERT_TRUE(WaitDriver(c, "arm-1"));
  auto& twin = StartSimArm("arm-1", ExamplePath("table2_sea_j1.json"), {"--token", "arm-token"});
  EXPECT_EQ(twin.WaitExit(std::chrono::seconds(10)), 1);
  EXPECT_NE(twin.Log().find("duplicate_name"), std::string::npos) << twin.Log();
  EXPECT_EQ(c.Drivers()->size(), 1u);
}

TEST_F(DriverE2eTest, ADriverKilledMidRunLeavesItsExecutionAborted) {
  url_ = daemon_->Start({"--workers", "1"});
  auto c = Connect();
  auto& arm = StartSimArm("arm-1", ExamplePath("table2_sea_j1.json"), {"--pace", "1"});
  ASSERT_TRUE(WaitDriver(c, "arm-1"));
  const std::string job = SucceededJob(c, "table2_sea_j1.json");
  const std::string id = (*c.Dispatch(job, "arm-1", 1000))["execution"];
  for (int i = 0; i < 250 && (*c.GetExecution(id))["status"] != "running"; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  arm.Kill(SIGKILL);
  const json e = WaitExecution(c, id, std::chrono::seconds(20));
  EXPECT_EQ(e["status"], "aborted");
  EXPECT_NE(e["reason"].get<std::string>().find("disconnected"), std::string::npos) << e.dump();
  EXPECT_TRUE(WaitDriver(c, "arm-1", false));
}

TEST_F(DriverE2eTest, ADriverReconnectsAfterTheDaemonRestarts) {
  url_ = daemon_->Start({"--workers", "1"});
  auto& arm = StartSimArm("arm-1", ExamplePath("table2_sea_j1.json"));
  {
    auto c = Connect();
    ASSERT_TRUE(WaitDriver(c, "arm-1"));
  }
  const std::string address = url_.substr(std::string("http://").size());
  daemon_->Kill(SIGKILL);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the arm backs off meanwhile
  DaemonProcess again(data_);
  // The same port: the arm reconnects to the address it knows.
  std::vector<std::string> args = {"--workers", "1", "--listen", address};
  url_ = again.Start(args);
  auto c = Connect();
  EXPECT_TRUE(WaitDriver(c, "arm-1", true, std::chrono::seconds(30))) << arm.Log();
  const std::string job = SucceededJob(c, "table2_sea_j2.json");
  const std::string execution = (*c.Dispatch(job, "arm-1", 2))["execution"];
  EXPECT_EQ(WaitExecution(c, execution)["status"], "completed");
  EXPECT_NE(arm.Log().find("reconnect"), std::string::npos);
}

}  // namespace
}  // namespace springtune
