// Issue 18: the time limits of a solve hold through every stage. solver.time_limit used to
// bound the optimiser alone: the springs of its trajectory (and of the best sinusoid) were
// integrated afterwards for as long as the doubling took (minutes for angles of 1e6 rad, a
// second or two at the bound of 1e3). A given trajectory had no limit but the daemon's
// --job-timeout; integration.time_limit is its own.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

json Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

json Solve(const json& task) {
  const ParsedTask parsed = ParseTask(task.dump());
  EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->message : "");
  if (!parsed.ok()) return json();
  const SolveOutcome out = SolveTask(*parsed.task);
  EXPECT_TRUE(out.result) << (out.error ? out.error->message : "");
  return out.result ? *out.result : json();
}

// Table III through waypoints 1000 rad apart: a sinusoid at once, whose springs take about
// 1.6 s to integrate to the largest grid.
json FarWaypoints(double time_limit) {
  json task = Example("table3_sea_j2_optimize.json");
  task["index"] = "JT";
  json& optimize = task["trajectory"]["optimize"];
  optimize["waypoints"][1]["q"] = {999.0, -999.0};
  optimize["harmonics"] = 1;
  optimize["max_harmonics"] = 1;
  optimize["solver"] = {{"time_limit", time_limit}};
  return task;
}

TEST(SolveTimeLimitTest, AnOptimizeTaskKeepsItsTimeLimitThroughTheSprings) {
  const json result = Solve(FarWaypoints(0.02));
  ASSERT_TRUE(result.is_object());
  EXPECT_EQ(result["solver"]["status"], "time_limit");
  EXPECT_LT(result["solver"]["time_ms"].get<double>(), 20.0 + 700.0);  // main: ~1,600 ms
  EXPECT_EQ(result["integration"]["timed_out"], true);
  EXPECT_EQ(result["integration"]["converged"], false);
  EXPECT_FALSE(result["solver"]["notes"].empty());
  EXPECT_TRUE(result["stiffness"].is_array());
}

TEST(SolveTimeLimitTest, AGivenTrajectoryHasATimeLimitOfItsOwn) {
  json task = testing::ContractTask();
  task["trajectory"]["fourier"]["joints"][0]["cos"] = {900.0};
  task["trajectory"]["fourier"]["joints"][1]["cos"] = {-900.0};
  task["integration"] = {{"time_limit", 0.001}};
  const json cut = Solve(task);
  ASSERT_TRUE(cut.is_object());
  EXPECT_EQ(cut["integration"]["timed_out"], true);
  EXPECT_LT(cut["integration"]["samples"].get<int>(), 65536);
  bool warned = false;
  for (const auto& w : cut["warnings"])
    warned |= w.get<std::string>().find("time limit") != std::string::npos;
  EXPECT_TRUE(warned) << cut["warnings"].dump();
  // The default limit (60 s) is far from the examples: they converge as before.
  const json full = Solve(testing::ContractTask());
  EXPECT_EQ(full["integration"]["timed_out"], false);
  EXPECT_EQ(full["integration"]["converged"], true);
}

// Issue 18's solve fuzzer: jt_high_gear_optimize.json with link 2's damping 5000 (was 0.005). The
// JT-optimal springs cancel the link torque to a millionth of the rigid arm's, so the optimum's
// J1 and J2 move by rounding amplified by that cancellation (~1e-9) on every grid: the doubling
// could never reach its tolerance of 1e-10 and went on to 65,536 samples (1.9 s, here; past the
// fuzzer's 20 s under load). Once the changes stop decreasing it stops, and the figures are
// those of the largest grid to the changes' size.
TEST(SolveTimeLimitTest, AnOptimumAtTheRoundingOfItsCancellationStopsTheDoubling) {
  json task = Example("jt_high_gear_optimize.json");
  task["robot"]["links"][1]["damping"] = 5000.0;
  task["output"]["sweep_points"] = 0;
  const json stopped = Solve(task);
  ASSERT_TRUE(stopped.is_object());
  EXPECT_LT(stopped["integration"]["samples"].get<int>(), 65536);
  EXPECT_EQ(stopped["integration"]["timed_out"], false);
  EXPECT_LT(stopped["integration"]["relative_change"].get<double>(), 1e-6);
  task["integration"] = {{"samples", 65536}};
  const json largest = Solve(task);
  ASSERT_TRUE(largest.is_object());
  for (const char* index : {"J1", "J2", "JT"}) {
    const double a = stopped["indices"][index].get<double>();
    const double b = largest["indices"][index].get<double>();
    EXPECT_NEAR(a, b, 1e-6 * std::fabs(b)) << index;
  }
}

}  // namespace
}  // namespace springtune::proto
