// The result document from a hand-made solution: every contract field present, joint-major
// arrays, and infinities and NaNs as null so the document is always valid JSON. For optimize
// tasks, from a hand-made OptimizeResult: the sinusoid entry, the solver block, the fourier
// series, and the errors of a failed optimisation.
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
  EXPECT_EQ(
      doc["integration"],
      json::parse(
          R"({"samples": 256, "relative_change": 1e-12, "converged": true, "timed_out": false})"));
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

// A hand-made optimisation: 3 harmonics, and its best sinusoid.
OptimizeResult FakeOptimizeResult(bool has_sinusoid) {
  OptimizeResult r;
  OptimizeSummary& s = r.summary;
  s.status = OptimizeStatus::kSolved;
  s.message = "Optimal Solution Found.";
  s.iterations = 42;
  s.time_ms = 300.0;
  s.constraint_violation = 1e-10;
  s.harmonics = 3;
  s.objective = 7.0;
  s.sinusoid_objective = has_sinusoid ? 9.0 : kNaN;
  s.objective_by_harmonics = {has_sinusoid ? 9.0 : kNaN, 7.5, 7.0};
  s.history = {{1, 0, 9.5, 0.1, 32}, {1, 1, 9.0, 0.0, 32}, {2, 2, kNaN, 0.0, 64}};
  r.trajectory.period = 2.0 * testing::kPi;
  r.trajectory.offset = Eigen::Vector2d(1.5, 0.0);
  r.trajectory.cos_coeff = Eigen::MatrixXd::Zero(2, 3);
  r.trajectory.sin_coeff = Eigen::MatrixXd::Zero(2, 3);
  r.trajectory.cos_coeff(0, 0) = -0.1;
  r.trajectory.sin_coeff(1, 2) = 0.25;
  r.has_sinusoid = has_sinusoid;
  if (has_sinusoid) {
    r.sinusoid.period = r.trajectory.period;
    r.sinusoid.offset = Eigen::Vector2d(1.5, 0.0);
    r.sinusoid.cos_coeff = Eigen::MatrixXd::Constant(2, 1, -0.1);
    r.sinusoid.sin_coeff = Eigen::MatrixXd::Constant(2, 1, 0.3);
  }
  return r;
}

// The sinusoid's own optimum: J2 = 9 against the optimised trajectory's 7.
StiffnessSolution FakeSinusoidSolution() {
  StiffnessSolution s = FakeSolution(true);
  s.springs = {{0.3, 0.0}, {0.4, 0.0}};
  s.indices = {6.0, 9.0, 12.0};
  for (ComparisonEntry& e : s.comparison) {
    if (e.label == "optimal") {
      e.springs = s.springs;
      e.total = s.indices;
    }
  }
  return s;
}

Task OptimizeTaskParsed() { return ParsedContractTask(testing::OptimizeTask()); }

TEST(ResultDocumentTest, OptimizeAddsSinusoidSolverAndFourier) {
  const Task task = OptimizeTaskParsed();
  const OptimizeResult result = FakeOptimizeResult(true);
  const StiffnessSolution sinusoid = FakeSinusoidSolution();
  const json doc = ResultDocument(task, FakeSolution(true), FakeSamples(4), 512.5,
                                  OptimizeOutcome{&result, &sinusoid});
  // The stiffness document of the optimised trajectory is all there.
  for (const char* field : {"stiffness", "preload", "indices", "savings_vs_rigid", "comparison",
                            "trajectory", "solver", "per_joint", "stiffness_sweep"}) {
    EXPECT_TRUE(doc.contains(field)) << field;
  }
  ASSERT_EQ(doc["comparison"].size(), 6u);
  const json& entry = doc["comparison"][5];
  EXPECT_EQ(entry["label"], "sinusoid");
  EXPECT_EQ(entry["stiffness"], json::parse("[0.3, 0.4]"));
  EXPECT_EQ(entry["indices"], json::parse(R"({"J1": 6.0, "J2": 9.0, "JT": 12.0})"));
  EXPECT_EQ(entry["per_joint"].size(), 2u);
  EXPECT_DOUBLE_EQ(doc["savings_vs_sinusoid"].get<double>(), 1.0 - 7.0 / 9.0);
  EXPECT_EQ(doc["sinusoid"]["fourier"]["joints"][1]["sin"], json::parse("[0.3]"));

  const json& solver = doc["solver"];
  EXPECT_EQ(solver["status"], "solved");
  EXPECT_EQ(solver["iterations"], 42);
  EXPECT_EQ(solver["time_ms"], 512.5);  // the whole solve, springs included
  EXPECT_EQ(solver["optimizer_time_ms"], 300.0);
  EXPECT_EQ(solver["constraint_violation"], 1e-10);
  EXPECT_EQ(solver["harmonics"], 3);
  EXPECT_EQ(solver["objective"], 7.0);
  EXPECT_EQ(solver["sinusoid_objective"], 9.0);
  EXPECT_EQ(solver["objective_by_harmonics"], json::parse("[9.0, 7.5, 7.0]"));
  EXPECT_EQ(solver["history"], json::parse(R"({"harmonics": [1, 1, 2], "iteration": [0, 1, 2],
      "objective": [9.5, 9.0, null], "infeasibility": [0.1, 0.0, 0.0], "samples": [32, 32, 64]})"));
  EXPECT_EQ(solver["message"], "Optimal Solution Found.");
  EXPECT_EQ(solver["notes"], json::array());

  const json& fourier = doc["fourier"];
  EXPECT_DOUBLE_EQ(fourier["period"].get<double>(), 2.0 * testing::kPi);
  ASSERT_EQ(fourier["joints"].size(), 2u);
  EXPECT_EQ(fourier["joints"][0], json::parse(R"({"offset": 1.5, "cos": [-0.1, 0.0, 0.0],
                                                  "sin": [0.0, 0.0, 0.0]})"));
  EXPECT_EQ(fourier["joints"][1]["sin"], json::parse("[0.0, 0.0, 0.25]"));
  EXPECT_EQ(json::parse(doc.dump()), doc);
}

TEST(ResultDocumentTest, OptimizeWithoutSinusoid) {
  const Task task = OptimizeTaskParsed();
  const OptimizeResult result = FakeOptimizeResult(false);
  const json doc = ResultDocument(task, FakeSolution(true), FakeSamples(4), 1.0,
                                  OptimizeOutcome{&result, nullptr});
  ASSERT_EQ(doc["comparison"].size(), 5u);
  for (const json& entry : doc["comparison"]) EXPECT_NE(entry["label"], "sinusoid");
  EXPECT_TRUE(doc.contains("sinusoid"));
  EXPECT_TRUE(doc["sinusoid"].is_null());
  EXPECT_TRUE(doc["savings_vs_sinusoid"].is_null());
  EXPECT_TRUE(doc["solver"]["sinusoid_objective"].is_null());
  EXPECT_TRUE(doc["solver"]["objective_by_harmonics"][0].is_null());  // NaN -> null
  ASSERT_EQ(doc["solver"]["notes"].size(), 1u);
  EXPECT_NE(doc["solver"]["notes"][0].get<std::string>().find("sinusoid"), std::string::npos);
  EXPECT_TRUE(doc["fourier"].is_object());
}

TEST(ResultDocumentTest, OptimizeStoppedEarlySaysSo) {
  const Task task = OptimizeTaskParsed();
  OptimizeResult result = FakeOptimizeResult(true);
  result.summary.status = OptimizeStatus::kIterationLimit;
  const StiffnessSolution sinusoid = FakeSinusoidSolution();
  const json doc = ResultDocument(task, FakeSolution(true), FakeSamples(4), 1.0,
                                  OptimizeOutcome{&result, &sinusoid});
  EXPECT_EQ(doc["solver"]["status"], "iteration_limit");
  ASSERT_EQ(doc["solver"]["notes"].size(), 1u);
  EXPECT_NE(doc["solver"]["notes"][0].get<std::string>().find("max_iterations"), std::string::npos);
}

TEST(ResultDocumentTest, StiffnessTasksHaveNoOptimizeParts) {
  const json doc = ResultDocument(ParsedContractTask(testing::ContractTask()), FakeSolution(true),
                                  FakeSamples(3), 1.0);
  for (const char* field : {"fourier", "sinusoid", "savings_vs_sinusoid"}) {
    EXPECT_FALSE(doc.contains(field)) << field;
  }
  EXPECT_EQ(doc["solver"], json::parse(R"({"iterations": 0, "time_ms": 1.0, "status": "solved"})"));
}

// The fourier block is a task's fourier trajectory: resubmitted, it reads back the same series.
TEST(ResultDocumentTest, FourierBlockIsAFourierTask) {
  const OptimizeResult result = FakeOptimizeResult(true);
  json task_doc = testing::ContractTask();
  task_doc["trajectory"] = {{"fourier", FourierDocument(result.trajectory)}};
  const Task task = ParsedContractTask(task_doc);
  EXPECT_EQ(task.trajectory.period, result.trajectory.period);
  EXPECT_EQ(task.trajectory.offset, result.trajectory.offset);
  EXPECT_EQ(task.trajectory.cos_coeff, result.trajectory.cos_coeff);
  EXPECT_EQ(task.trajectory.sin_coeff, result.trajectory.sin_coeff);
}

TEST(OptimizeErrorTest, InfeasibleWaypointGetsItsPath) {
  const Task task = OptimizeTaskParsed();
  OptimizeSummary summary;
  summary.status = OptimizeStatus::kInfeasible;
  // Messages count waypoints from 1, pointers from 0.
  summary.message = "waypoint 2: the point (0.3, 0) m is out of reach";
  const Error error = OptimizeError(task, summary);
  EXPECT_EQ(error.code, "infeasible");
  EXPECT_EQ(error.path, "/trajectory/optimize/waypoints/1");
  EXPECT_EQ(error.message.rfind(error.path + ": ", 0), 0u) << error.message;
  EXPECT_NE(error.message.find("out of reach"), std::string::npos) << error.message;

  summary.message = "waypoint 7: not one of this task's";  // only 2 waypoints
  EXPECT_EQ(OptimizeError(task, summary).path, "/trajectory/optimize");
  summary.message = "no trajectory meets the waypoints and the joint limits";
  EXPECT_EQ(OptimizeError(task, summary).path, "/trajectory/optimize");
  EXPECT_EQ(OptimizeError(task, summary).code, "infeasible");
}

TEST(OptimizeErrorTest, OtherFailuresAreTheSolvers) {
  const Task task = OptimizeTaskParsed();
  OptimizeSummary summary;
  summary.status = OptimizeStatus::kFailed;
  summary.message = "Ipopt: restoration failed";
  const Error error = OptimizeError(task, summary);
  EXPECT_EQ(error.code, "solver_failed");
  EXPECT_TRUE(error.path.empty());
  EXPECT_EQ(error.message, "Ipopt: restoration failed");
  summary.message.clear();
  EXPECT_FALSE(OptimizeError(task, summary).message.empty());
}

TEST(ResultDocumentTest, NumberOrNull) {
  EXPECT_TRUE(NumberOrNull(kInfinity).is_null());
  EXPECT_TRUE(NumberOrNull(-kInfinity).is_null());
  EXPECT_TRUE(NumberOrNull(kNaN).is_null());
  EXPECT_EQ(NumberOrNull(-0.5), -0.5);
}

}  // namespace
}  // namespace springtune::proto
