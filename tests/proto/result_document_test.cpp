// The result document from a hand-made solution: every contract field present, joint-major
// arrays, and infinities and NaNs as null so the document is always valid JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "springtune/proto/result.hpp"
#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

Task ParsedContractTask(const json& doc) {
  ParsedTask parsed = ParseTaskJson(doc);
  EXPECT_TRUE(parsed.ok());
  return *parsed.task;
}

StiffnessSolution FakeSolution(bool with_jt) {
  StiffnessSolution s;
  s.springs = {{0.21, 0.0}, {kInfinity, 0.0}};
  s.per_joint = {{1.0, 2.0, with_jt ? 3.0 : kNaN}, {4.0, 5.0, with_jt ? 6.0 : kNaN}};
  s.indices = {5.0, 7.0, with_jt ? 9.0 : kNaN};
  s.savings_vs_rigid = 0.62;
  for (const char* label : {"optimal", "rigid", "stiffness_min", "stiffness_max", "catalogue"}) {
    ComparisonEntry e;
    e.label = label;
    e.springs = s.springs;
    e.per_joint = s.per_joint;
    e.total = s.indices;
    s.comparison.push_back(e);
  }
  for (int j = 0; j < 2; ++j) {
    StiffnessSweep sweep;
    sweep.stiffness = {0.05, 0.1, 0.2};
    sweep.preload = {0.1, 0.2, 0.3};
    sweep.values = {{1, 2, kNaN}, {1, 2, kNaN}, {1, 2, kNaN}};
    s.sweeps.push_back(sweep);
  }
  s.integration_samples = 256;
  s.relative_change = 1e-12;
  s.converged = true;
  return s;
}

TrajectorySamples FakeSamples(int n) {
  TrajectorySamples t;
  t.period = 1.3963;
  t.t.resize(n);
  for (int k = 0; k < n; ++k) t.t(k) = t.period * k / n;
  t.q = Eigen::MatrixXd::Constant(2, n, 1.0);
  t.q(1, 0) = 2.0;
  t.dq = t.ddq = t.theta = t.tau = t.omega = t.q;
  t.tau(0, 1) = kNaN;
  return t;
}

TEST(ResultDocumentTest, HasTheContractFields) {
  const Task task = ParsedContractTask(testing::ContractTask());
  const json doc = ResultDocument(task, FakeSolution(true), FakeSamples(4), 12.5);
  for (const char* field :
       {"stiffness", "preload", "indices", "savings_vs_rigid", "comparison", "trajectory", "solver",
        "index", "actuator", "per_joint", "stiffness_sweep", "integration"}) {
    EXPECT_TRUE(doc.contains(field)) << field;
  }
  EXPECT_EQ(doc["index"], "J2");
  EXPECT_EQ(doc["actuator"], "sea");
  EXPECT_EQ(doc["stiffness"], json::parse("[0.21, null]"));  // +inf (rigid) -> null
  EXPECT_TRUE(doc["preload"].is_null());
  EXPECT_EQ(doc["indices"], json::parse(R"({"J1": 5.0, "J2": 7.0, "JT": 9.0})"));
  EXPECT_EQ(doc["savings_vs_rigid"], 0.62);
  ASSERT_EQ(doc["comparison"].size(), 5u);
  EXPECT_EQ(doc["comparison"][1]["label"], "rigid");
  EXPECT_FALSE(doc["comparison"][0].contains("preload"));
  EXPECT_EQ(doc["comparison"][0]["per_joint"][1]["J2"], 5.0);
  EXPECT_EQ(doc["per_joint"][0], json::parse(R"({"J1": 1.0, "J2": 2.0, "JT": 3.0})"));
  ASSERT_EQ(doc["stiffness_sweep"].size(), 2u);
  EXPECT_FALSE(doc["stiffness_sweep"][0].contains("preload"));
  EXPECT_EQ(doc["stiffness_sweep"][0]["stiffness"].size(), 3u);
  EXPECT_TRUE(doc["stiffness_sweep"][0]["JT"][0].is_null());
  EXPECT_EQ(doc["integration"],
            json::parse(R"({"samples": 256, "relative_change": 1e-12, "converged": true})"));
  EXPECT_EQ(doc["solver"]["iterations"], 0);
  EXPECT_EQ(doc["solver"]["time_ms"], 12.5);
  EXPECT_EQ(doc["solver"]["status"], "solved");
}

TEST(ResultDocumentTest, TrajectoryIsJointMajor) {
  const Task task = ParsedContractTask(testing::ContractTask());
  const json traj = ResultDocument(task, FakeSolution(true), FakeSamples(4), 0.0)["trajectory"];
  EXPECT_EQ(traj["period"], 1.3963);
  EXPECT_EQ(traj["t"].size(), 4u);
  EXPECT_DOUBLE_EQ(traj["t"][1].get<double>(), 1.3963 / 4);
  for (const char* key : {"q", "qd", "qdd", "theta", "tau", "omega"}) {
    ASSERT_EQ(traj[key].size(), 2u) << key;
    EXPECT_EQ(traj[key][0].size(), 4u) << key;
  }
  EXPECT_EQ(traj["q"][1][0], 2.0);
  EXPECT_TRUE(traj["tau"][0][1].is_null());  // NaN -> null
}

TEST(ResultDocumentTest, NoMotorsMeansNullJt) {
  json task_doc = testing::ContractTask();
  for (auto& joint : task_doc["actuator"]["joints"]) joint.erase("motor");
  const Task task = ParsedContractTask(task_doc);
  const json doc = ResultDocument(task, FakeSolution(false), FakeSamples(3), 1.0);
  EXPECT_TRUE(doc["indices"]["JT"].is_null());
  EXPECT_TRUE(doc["per_joint"][1]["JT"].is_null());
  EXPECT_TRUE(doc["comparison"][0]["indices"]["JT"].is_null());
  // Always serialisable and reads back.
  EXPECT_EQ(json::parse(doc.dump()), doc);
}

TEST(ResultDocumentTest, PeaCarriesPreloads) {
  const Task task = ParsedContractTask(testing::PeaTask());
  const json doc = ResultDocument(task, FakeSolution(true), FakeSamples(3), 1.0);
  EXPECT_EQ(doc["actuator"], "pea");
  ASSERT_TRUE(doc["preload"].is_array());
  EXPECT_EQ(doc["preload"].size(), 2u);
  EXPECT_TRUE(doc["comparison"][0].contains("preload"));
  EXPECT_EQ(doc["stiffness_sweep"][1]["preload"], json::parse("[0.1, 0.2, 0.3]"));
}

TEST(ResultDocumentTest, NameIsEchoed) {
  json task_doc = testing::ContractTask();
  task_doc["name"] = "Table II";
  const json doc =
      ResultDocument(ParsedContractTask(task_doc), FakeSolution(true), FakeSamples(3), 1.0);
  EXPECT_EQ(doc["name"], "Table II");
}

TEST(ResultDocumentTest, NumberOrNull) {
  EXPECT_TRUE(NumberOrNull(kInfinity).is_null());
  EXPECT_TRUE(NumberOrNull(-kInfinity).is_null());
  EXPECT_TRUE(NumberOrNull(kNaN).is_null());
  EXPECT_EQ(NumberOrNull(-0.5), -0.5);
}

}  // namespace
}  // namespace springtune::proto
