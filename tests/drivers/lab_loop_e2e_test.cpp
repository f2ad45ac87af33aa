// The lab's loop made safe and complete (issue 15), end to end with the real daemon, real
// springtune-sim-arm processes and the client library: a job refused by an arm of another robot
// (and accepted by one within the tolerance), planar and URDF; the paper's Table IV from one
// job (optimal, rigid, 3x and 0.4x springs dispatched to one adjustable arm, each measured
// within 2 % of its own prediction, the optimal ones the least J1); an arm's joint limits
// refusing a reference beyond them; the springs a run set shown in the driver list; telemetry
// carrying the reference beside the measurements; and the task read back byte for byte.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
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
using springtune::testing::SimArmProcess;
using Clock = std::chrono::steady_clock;

using springtune::testing::ExamplePath;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class LabLoopTest : public springtune::testing::DaemonWithArmsTest {
 protected:
  LabLoopTest() : DaemonWithArmsTest("lab-loop") {}
  void SetUp() override {
    DaemonWithArmsTest::SetUp();
    url_ = daemon_->Start({"--workers", "1"});
  }
  client::Client Connect() {
    client::ClientOptions o;
    o.server = url_;
    return std::move(client::Client::Create(o).value());
  }
  // A task file in the test's folder: `doc` as written.
  std::string WriteTask(const std::string& name, const json& doc) {
    const std::string path = data_ + "/" + name;
    std::ofstream(path) << doc.dump(2);
    return path;
  }
  SimArmProcess& StartArm(client::Client& c, const std::string& name, const std::string& arm_file,
                          const std::vector<std::string>& extra = {}) {
    SimArmProcess& arm = StartSimArm(name, arm_file, extra);
    EXPECT_TRUE(Driver(c, name).is_object()) << "driver " << name << " never connected";
    return arm;
  }
  // The driver's entry of GET /v1/drivers, waiting up to 20 s for it; null if it never came.
  json Driver(client::Client& c, const std::string& name) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < deadline) {
      if (const auto list = c.Drivers()) {
        for (const auto& d : *list) {
          if (d["name"] == name) return d;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return json();
  }
  std::string SucceededJob(client::Client& c, const std::string& task_text) {
    const std::string id = c.Submit(task_text)->id;
    for (int i = 0; i < 1500; ++i) {
      const auto r = c.Result(id);
      if (r && r->status == "succeeded") return id;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "job " << id << " did not succeed";
    return id;
  }
  json WaitExecution(client::Client& c, const std::string& id) {
    const auto deadline = Clock::now() + std::chrono::seconds(90);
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

// Finding 1: the Table II job (0.1 m links) on an arm of 0.3 / 0.25 m links is refused by the
// daemon before anything is sent (409 "model", the fields named); on an arm whose links differ
// by 1 % (within the default 2 %) it runs.
TEST_F(LabLoopTest, AJobForAnotherPlanarRobotIsRefusedAndARightOneWithinToleranceRuns) {
  auto c = Connect();
  const json task = json::parse(ReadFile(ExamplePath("table2_sea_j1.json")));
  json other = task;
  other["robot"]["links"][0]["length"] = 0.3;
  other["robot"]["links"][1]["length"] = 0.25;
  json close = task;
  close["robot"]["links"][0]["length"] = 0.101;
  close["robot"]["links"][1]["mass"] = 0.0505;
  StartArm(c, "big", WriteTask("big.json", other));
  StartArm(c, "close", WriteTask("close.json", close));
  const std::string job = SucceededJob(c, task.dump());

  const auto refused = c.Dispatch(job, "big", 1);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().http_status, 409);
  EXPECT_EQ(refused.error().code, "model");
  const std::string& message = refused.error().message;
  EXPECT_NE(message.find("robot/links/0/length"), std::string::npos) << message;
  EXPECT_NE(message.find("robot/links/1/length"), std::string::npos) << message;
  EXPECT_NE(message.find("the arm has 0.3, the job 0.1"), std::string::npos) << message;
  EXPECT_TRUE((*c.GetJob(job))["executions"].empty()) << "nothing was sent, nothing recorded";

  const auto sent = c.Dispatch(job, "close", 1);
  ASSERT_TRUE(sent) << sent.error().message;
  const json e = WaitExecution(c, (*sent)["execution"]);
  EXPECT_EQ(e["status"], "completed") << e.dump();
}

// Finding 1 for a URDF robot: a link 30 % heavier in the arm's URDF is refused, naming the joint.
TEST_F(LabLoopTest, AJobForAnotherUrdfRobotIsRefusedNamingTheJoint) {
  auto c = Connect();
  std::string text = ReadFile(ExamplePath("urdf_three_dof_fourier.json"));
  ASSERT_FALSE(proto::InlineUrdfFile(&text, std::string(SPRINGTUNE_SOURCE_DIR) + "/examples"));
  const json task = json::parse(text);
  json heavier = task;
  std::string urdf = heavier["robot"]["urdf"];
  const std::size_t at = urdf.rfind("<mass value=\"");  // the last link, on the chain
  ASSERT_NE(at, std::string::npos);
  const std::size_t start = at + std::string("<mass value=\"").size();
  const std::size_t end = urdf.find('"', start);
  const double mass = std::stod(urdf.substr(start, end - start));
  urdf.replace(start, end - start, std::to_string(mass * 1.3));
  heavier["robot"]["urdf"] = urdf;
  StartArm(c, "heavy", WriteTask("heavy.json", heavier));
  StartArm(c, "same", WriteTask("same.json", task));
  const std::string job = SucceededJob(c, text);
  const auto refused = c.Dispatch(job, "heavy", 1);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().http_status, 409);
  EXPECT_EQ(refused.error().code, "model");
  EXPECT_NE(refused.error().message.find("mass"), std::string::npos) << refused.error().message;
  const auto sent = c.Dispatch(job, "same", 1);
  ASSERT_TRUE(sent) << sent.error().message;
  EXPECT_EQ(WaitExecution(c, (*sent)["execution"])["status"], "completed");
}

// Findings 2 and 4: the paper's Table IV from one job. The Table II job's reference is
// re-planned for the optimal, rigid, 3x and 0.4x springs and run on one adjustable arm: each
// set is measured within 2 % of its own prediction, the optimal springs measure the least J1,
// the executions list says which springs ran, and the driver list shows the springs the last
// run set.
TEST_F(LabLoopTest, TableIvFromOneJob) {
  auto c = Connect();
  StartArm(c, "bench", ExamplePath("table2_sea_j1.json"));
  const std::string job = SucceededJob(c, ReadFile(ExamplePath("table2_sea_j1.json")));
  const json result = c.Result(job)->result;
  const double k1 = result["stiffness"][0], k2 = result["stiffness"][1];
  const std::vector<std::pair<std::string, json>> sets = {
      {"optimal", "optimal"},
      {"rigid", "rigid"},
      {"3x", json::array({3 * k1, 3 * k2})},
      {"0.4x", json::array({0.4 * k1, 0.4 * k2})}};
  std::map<std::string, json> runs;
  std::printf("%-8s %12s %12s %8s %10s\n", "springs", "J1 measured", "J1 predicted", "diff",
              "I_RMS [A]");
  for (const auto& [label, springs] : sets) {
    const auto sent = c.Dispatch(job, "bench", 2, springs);
    ASSERT_TRUE(sent) << label << ": " << sent.error().message;
    const json e = WaitExecution(c, (*sent)["execution"]);
    ASSERT_EQ(e["status"], "completed") << label << ": " << e.dump();
    const json& report = e["report"];
    const double measured = report["measured"]["J1"], predicted = report["predicted"]["J1"];
    double i_rms = 0.0;
    for (const auto& i : report["i_rms"]) i_rms += i.get<double>();
    std::printf("%-8s %12.6g %12.6g %+7.3f%% %10.5f\n", label.c_str(), measured, predicted,
                100.0 * (measured / predicted - 1.0), i_rms);
    EXPECT_NEAR(measured, predicted, 0.02 * predicted) << label;
    EXPECT_EQ(e["predicted"], report["predicted"]);
    runs[label] = e;
    // The driver list shows what the run set (finding 4).
    const json d = Driver(c, "bench");
    EXPECT_EQ(d["spring_set"], e["springs"]["set"]) << d.dump();
    EXPECT_EQ(d["springs"], e["springs"]["springs"]) << d.dump();
  }
  EXPECT_EQ(runs["optimal"]["springs"]["set"], "optimal");
  EXPECT_EQ(runs["rigid"]["springs"]["set"], "rigid");
  EXPECT_EQ(runs["3x"]["springs"]["set"], "custom");
  EXPECT_EQ(runs["3x"]["springs"]["springs"][0]["stiffness"].get<double>(), 3 * k1);
  EXPECT_TRUE(runs["rigid"]["springs"]["springs"][0]["rigid"].get<bool>());
  // The rigid prediction is the result's own comparison entry.
  for (const auto& entry : result["comparison"]) {
    if (entry["label"] == "rigid") {
      const double rigid = entry["indices"]["J1"];
      EXPECT_NEAR(runs["rigid"]["predicted"]["J1"].get<double>(), rigid, 1e-9 * rigid);
    }
  }
  const double optimal = runs["optimal"]["report"]["measured"]["J1"];
  for (const char* other : {"rigid", "3x", "0.4x"}) {
    EXPECT_LT(optimal, runs[other]["report"]["measured"]["J1"].get<double>()) << other;
  }
  // GET /v1/jobs/{id}/executions: all four, newest first.
  const json list = *c.Executions(job);
  ASSERT_EQ(list["executions"].size(), 4u);
  EXPECT_EQ(list["executions"][0]["springs"]["set"], "custom");
  EXPECT_EQ(list["executions"][3]["springs"]["set"], "optimal");
  // A set the job cannot have: 400 at /springs.
  const auto bad = c.Dispatch(job, "bench", 1, json::array({1.0}));
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().http_status, 400);
  EXPECT_EQ(bad.error().path, "/springs");
  const auto unknown = c.Dispatch(job, "bench", 1, "softest");
  ASSERT_FALSE(unknown);
  EXPECT_EQ(unknown.error().http_status, 400);
  // The catalogue's springs (the example has a catalogue) run too.
  const auto catalogue = c.Dispatch(job, "bench", 1, "catalogue");
  ASSERT_TRUE(catalogue) << catalogue.error().message;
  EXPECT_EQ(WaitExecution(c, (*catalogue)["execution"])["status"], "completed");
}

// Finding 3: an arm built from a task with ±1 rad joint limits announces them and refuses
// ("limits") the Table II reference, which reaches 1.95 rad on joint 1; the message counts
// joints from 1.
TEST_F(LabLoopTest, AnArmsJointLimitsRefuseAReferenceBeyondThem) {
  auto c = Connect();
  const json task = json::parse(ReadFile(ExamplePath("table2_sea_j1.json")));
  json limited = task;
  limited["trajectory"] = {{"optimize",
                            {{"period", 2.0},
                             {"waypoints", json::array({{{"time", 0.0}, {"q", {0.0, 0.0}}}})},
                             {"joint_limits", json::array({{{"min", -1.0}, {"max", 1.0}},
                                                           {{"min", -1.0}, {"max", 1.0}}})}}}};
  StartArm(c, "limited", WriteTask("limited.json", limited));
  const json d = Driver(c, "limited");
  ASSERT_EQ(d["limits"].size(), 2u) << d.dump();
  EXPECT_EQ(d["limits"][0]["position_max"], 1.0);
  const std::string job = SucceededJob(c, task.dump());
  const auto sent = c.Dispatch(job, "limited", 1);
  ASSERT_TRUE(sent) << sent.error().message;
  const json e = WaitExecution(c, (*sent)["execution"]);
  EXPECT_EQ(e["status"], "refused");
  const std::string reason = e["reason"];
  EXPECT_EQ(reason.rfind("limits: joint 1's position reference reaches 1.95", 0), 0u) << reason;
}

// Finding 5: the telemetry carries q_d, θ_d, τ_d and τ beside the measurements; q_d is the
// dispatched reference (the Table II trajectory q1 = 0.45 cos 4.5t + 1.5) at the sample times.
TEST_F(LabLoopTest, TelemetryCarriesTheReferenceOfTheDispatch) {
  auto c = Connect();
  StartArm(c, "arm", ExamplePath("table2_sea_j1.json"));
  const std::string job = SucceededJob(c, ReadFile(ExamplePath("table2_sea_j1.json")));
  const auto sent = c.Dispatch(job, "arm", 1);
  ASSERT_TRUE(sent);
  const std::string execution = (*sent)["execution"];
  ASSERT_EQ(WaitExecution(c, execution)["status"], "completed");
  const json t = *c.Telemetry(execution);
  ASSERT_GT(t["t"].size(), 100u);
  for (const char* key : {"q_d", "theta_d", "tau_d", "tau"}) {
    ASSERT_EQ(t[key].size(), 2u) << key;
    EXPECT_EQ(t[key][0].size(), t["t"].size()) << key;
  }
  const double omega = 4.5;
  double worst = 0.0, tracking = 0.0;
  for (std::size_t k = 0; k < t["t"].size(); ++k) {
    const double time = t["t"][k];
    worst = std::max(
        worst, std::fabs(t["q_d"][0][k].get<double>() - (1.5 + 0.45 * std::cos(omega * time))));
    worst = std::max(
        worst, std::fabs(t["q_d"][1][k].get<double>() - (0.1 + 1.5 * std::cos(omega * time))));
    tracking =
        std::max(tracking, std::fabs(t["q"][0][k].get<double>() - t["q_d"][0][k].get<double>()));
  }
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(tracking, 1e-3);  // measured beside desired: the arm follows it
}

// Finding 6: the task reads back exactly as submitted, and the job document points at it.
TEST_F(LabLoopTest, TheTaskReadsBackByteForByte) {
  auto c = Connect();
  // Odd spacing and a number written as 1.50: kept as they came, not re-serialised.
  std::string text = "  \n" + ReadFile(ExamplePath("table2_sea_j1.json")) + "\n\n";
  const std::size_t offset = text.find("\"offset\": 1.5,");
  ASSERT_NE(offset, std::string::npos);
  text.replace(offset, 14, "\"offset\" :   1.50,");
  const std::string id = c.Submit(text)->id;
  const auto back = c.GetTask(id);
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(*back, text);
  EXPECT_EQ((*c.GetJob(id))["task_url"], "/v1/jobs/" + id + "/task");
}

}  // namespace
}  // namespace springtune
