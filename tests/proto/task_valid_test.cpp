// Valid task documents: the contract's example read field by field, the defaults, samples
// converted to a Fourier series, optimised trajectories (joint and Cartesian waypoints, limits,
// solver settings), and every file of examples/.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
using testing::CartesianTask;
using testing::ContractTask;
using testing::kContractExample;
using testing::OneLinkTask;
using testing::OptimizeTask;
using testing::PeaTask;
using testing::SamplesTask;
using testing::ThreeLinkTask;

Task ParseOk(const std::string& text) {
  ParsedTask parsed = ParseTask(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->code + ": " + parsed.error->message
                                            : std::string("no error either"));
  EXPECT_FALSE(parsed.error.has_value());
  return parsed.ok() ? *parsed.task : Task{};
}

TEST(ValidTaskTest, ContractExampleParsesWithItsValues) {
  const Task task = ParseOk(kContractExample);
  EXPECT_TRUE(task.name.empty());
  EXPECT_EQ(task.robot.planar->plane, Plane::kHorizontal);
  ASSERT_EQ(task.robot.dof(), 2);
  for (const Link& link : task.robot.planar->links) {
    EXPECT_DOUBLE_EQ(link.length, 0.10);
    EXPECT_DOUBLE_EQ(link.mass, 0.2);
    EXPECT_DOUBLE_EQ(link.com, 0.05);
    EXPECT_DOUBLE_EQ(link.inertia, 1.7e-4);
    EXPECT_DOUBLE_EQ(link.damping, 0.01);
  }
  EXPECT_EQ(task.actuation.type, ActuatorType::kSea);
  ASSERT_EQ(task.actuation.joints.size(), 2u);
  for (const JointActuator& joint : task.actuation.joints) {
    EXPECT_DOUBLE_EQ(joint.motor_inertia, 0.01);
    EXPECT_DOUBLE_EQ(joint.k_min, 0.05);
    EXPECT_DOUBLE_EQ(joint.k_max, 0.82);
    EXPECT_EQ(joint.preload_min, -kInfinity);
    EXPECT_EQ(joint.preload_max, kInfinity);
    EXPECT_TRUE(joint.catalogue.empty());
    ASSERT_TRUE(joint.motor.has_value());
    EXPECT_DOUBLE_EQ(joint.motor->resistance, 3.69);
    EXPECT_DOUBLE_EQ(joint.motor->torque_constant, 0.0184);
    EXPECT_DOUBLE_EQ(joint.motor->gear_ratio, 186.0);
    EXPECT_DOUBLE_EQ(joint.motor->recovery, 0.0);
  }
  EXPECT_EQ(task.index, CostIndex::kJ2);
  EXPECT_EQ(task.kind, Task::Kind::kFourier);
  EXPECT_DOUBLE_EQ(task.trajectory.period, 1.3963);
  ASSERT_EQ(task.trajectory.dof(), 2);
  ASSERT_EQ(task.trajectory.harmonics(), 1);
  EXPECT_DOUBLE_EQ(task.trajectory.offset(0), 1.5);
  EXPECT_DOUBLE_EQ(task.trajectory.offset(1), 0.1);
  EXPECT_DOUBLE_EQ(task.trajectory.cos_coeff(0, 0), 0.45);
  EXPECT_DOUBLE_EQ(task.trajectory.cos_coeff(1, 0), 1.5);
  EXPECT_DOUBLE_EQ(task.trajectory.sin_coeff(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(task.trajectory.sin_coeff(1, 0), 0.0);
  EXPECT_EQ(task.output_samples, 256);
  EXPECT_TRUE(task.optimize_task.waypoints.empty());
}

TEST(ValidTaskTest, DefaultsWhenOptionalPartsAreLeftOut) {
  json doc = ContractTask();
  doc.erase("output");
  doc["actuator"]["joints"][0]["stiffness"].erase("max");
  doc["actuator"]["joints"][1]["stiffness"]["max"] = nullptr;  // null reads as unbounded too
  doc["actuator"]["joints"][1].erase("motor");
  const Task task = ParseOk(doc.dump());
  const StiffnessOptions defaults;
  EXPECT_EQ(task.output_samples, 256);
  EXPECT_EQ(task.stiffness_options.sweep_points, 64);
  EXPECT_EQ(task.stiffness_options.integration_samples, 0);
  EXPECT_EQ(task.stiffness_options.convergence_tolerance, 1e-10);
  EXPECT_EQ(task.stiffness_options.min_integration_samples, defaults.min_integration_samples);
  EXPECT_EQ(task.stiffness_options.max_integration_samples, defaults.max_integration_samples);
  EXPECT_EQ(task.actuation.joints[0].k_max, kInfinity);
  EXPECT_EQ(task.actuation.joints[1].k_max, kInfinity);
  EXPECT_TRUE(task.actuation.joints[0].motor.has_value());
  EXPECT_FALSE(task.actuation.joints[1].motor.has_value());
}

TEST(ValidTaskTest, OutputAndIntegrationReachTheOptions) {
  json doc = ContractTask();
  doc["name"] = "Table II, assumed masses";
  doc["output"] = {{"samples", 100.0}, {"sweep_points", 0}};  // 100.0 is an integer
  doc["integration"] = {{"samples", 512}, {"tolerance", 1e-12}};
  doc["actuator"]["joints"][0]["stiffness"]["catalogue"] = {0.05, 0.08, 0.1, 0.22};
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.name, "Table II, assumed masses");
  EXPECT_EQ(task.output_samples, 100);
  EXPECT_EQ(task.stiffness_options.sweep_points, 0);
  EXPECT_EQ(task.stiffness_options.integration_samples, 512);
  EXPECT_EQ(task.stiffness_options.convergence_tolerance, 1e-12);
  EXPECT_EQ(task.actuation.joints[0].catalogue, (std::vector<double>{0.05, 0.08, 0.1, 0.22}));
  EXPECT_TRUE(task.stiffness_options.Validate().empty());
}

TEST(ValidTaskTest, LargeFixedIntegrationGridIsAccepted) {
  json doc = ContractTask();
  doc["integration"] = {{"samples", kMaxIntegrationSamples}};
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.stiffness_options.integration_samples, kMaxIntegrationSamples);
  EXPECT_TRUE(task.stiffness_options.Validate().empty()) << task.stiffness_options.Validate();
}

TEST(ValidTaskTest, PeaWithPreloadBounds) {
  json doc = PeaTask();
  doc["robot"]["plane"] = "vertical";
  doc["actuator"]["joints"][1]["preload"] = {{"min", -0.25}, {"max", 0.5}};
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.robot.planar->plane, Plane::kVertical);
  EXPECT_EQ(task.actuation.type, ActuatorType::kPea);
  EXPECT_DOUBLE_EQ(task.actuation.joints[0].k_min, 0.0);
  EXPECT_DOUBLE_EQ(task.actuation.joints[0].k_max, 2.0);
  EXPECT_DOUBLE_EQ(task.actuation.joints[0].preload_min, -3.2);
  EXPECT_DOUBLE_EQ(task.actuation.joints[0].preload_max, 3.2);
  EXPECT_DOUBLE_EQ(task.actuation.joints[1].preload_min, -0.25);
  EXPECT_DOUBLE_EQ(task.actuation.joints[1].preload_max, 0.5);
}

TEST(ValidTaskTest, FourierSeriesOfDifferentLengthsArePadded) {
  json doc = ContractTask();
  auto& joints = doc["trajectory"]["fourier"]["joints"];
  joints[0] = {{"offset", 1.0}, {"cos", json::array()}, {"sin", json::array()}};  // constant
  joints[1] = {{"offset", 0.0}, {"sin", {0.1, 0.2, 0.3}}};  // cos left out: zeros
  const Task task = ParseOk(doc.dump());
  ASSERT_EQ(task.trajectory.harmonics(), 3);
  EXPECT_EQ(task.trajectory.cos_coeff.row(0).norm(), 0.0);
  EXPECT_EQ(task.trajectory.sin_coeff.row(0).norm(), 0.0);
  EXPECT_EQ(task.trajectory.cos_coeff.row(1).norm(), 0.0);
  EXPECT_DOUBLE_EQ(task.trajectory.sin_coeff(1, 2), 0.3);
}

TEST(ValidTaskTest, SamplesConvertToTheirFourierSeries) {
  // q_j = B_j + A_j cos(Ωt) on 16 samples: the series must give back B_j and A_j.
  json doc = SamplesTask(16);
  Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.kind, Task::Kind::kSamples);
  EXPECT_DOUBLE_EQ(task.trajectory.period, 1.3963);
  EXPECT_EQ(task.trajectory.harmonics(), MaxResolvedHarmonic(16));  // every resolved harmonic
  EXPECT_NEAR(task.trajectory.offset(0), 1.5, 1e-12);
  EXPECT_NEAR(task.trajectory.offset(1), 0.1, 1e-12);
  EXPECT_NEAR(task.trajectory.cos_coeff(0, 0), 0.45, 1e-12);
  EXPECT_NEAR(task.trajectory.cos_coeff(1, 0), 1.5, 1e-12);
  EXPECT_NEAR(task.trajectory.sin_coeff.cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR(
      task.trajectory.cos_coeff.rightCols(task.trajectory.harmonics() - 1).cwiseAbs().maxCoeff(),
      0.0, 1e-12);

  doc["trajectory"]["samples"]["max_harmonic"] = 3;
  task = ParseOk(doc.dump());
  EXPECT_EQ(task.trajectory.harmonics(), 3);
  EXPECT_NEAR(task.trajectory.cos_coeff(1, 0), 1.5, 1e-12);
}

TEST(ValidTaskTest, SamplesKeepAtMostTheHarmonicLimitByDefault) {
  const Task task = ParseOk(SamplesTask(1000).dump());
  EXPECT_EQ(task.trajectory.harmonics(), kMaxHarmonics);
  EXPECT_NEAR(task.trajectory.cos_coeff(0, 0), 0.45, 1e-12);
}

TEST(ValidTaskTest, FewestSamplesForTheHighestHarmonic) {
  json doc = SamplesTask(7);  // 7 samples resolve harmonics up to 3
  doc["trajectory"]["samples"]["max_harmonic"] = 3;
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.trajectory.harmonics(), 3);
}

TEST(ValidTaskTest, TableThreeOptimizeTask) {
  const Task task = ParseOk(OptimizeTask().dump());
  EXPECT_EQ(task.kind, Task::Kind::kOptimize);
  EXPECT_STREQ(ToString(task.kind), "optimize");
  EXPECT_EQ(task.trajectory.dof(), 0);  // the optimiser chooses it
  const TrajectoryTask& t = task.optimize_task;
  EXPECT_DOUBLE_EQ(t.period, 2.0 * testing::kPi);
  ASSERT_EQ(t.waypoints.size(), 2u);
  EXPECT_EQ(t.waypoints[0].time, 0.0);
  EXPECT_DOUBLE_EQ(t.waypoints[1].time, testing::kPi);
  ASSERT_TRUE(t.waypoints[0].q.has_value());
  ASSERT_TRUE(t.waypoints[1].q.has_value());
  EXPECT_EQ(*t.waypoints[0].q, Eigen::Vector2d(1.4, -1.7));
  EXPECT_EQ(*t.waypoints[1].q, Eigen::Vector2d(1.6, 1.7));
  for (const Waypoint& w : t.waypoints) {
    EXPECT_FALSE(w.point.has_value());
    EXPECT_TRUE(w.rest);
  }
  EXPECT_TRUE(t.joint_limits.empty());
  EXPECT_TRUE(t.torque_limit.empty());
  EXPECT_TRUE(t.speed_limit.empty());

  // The defaults of the optimiser.
  const OptimizeOptions defaults;
  const OptimizeOptions& o = task.optimize_options;
  EXPECT_EQ(o.harmonics, 0);  // automatic
  EXPECT_EQ(o.max_harmonics, 10);
  EXPECT_EQ(o.max_iterations, 500);
  EXPECT_EQ(o.tolerance, 1e-8);
  EXPECT_EQ(o.time_limit_s, 120.0);
  EXPECT_EQ(o.samples, 0);
  EXPECT_EQ(o.min_improvement, defaults.min_improvement);
  EXPECT_FALSE(o.on_iteration);
  EXPECT_TRUE(o.Validate().empty());
  // The stiffness options are read as for every other kind.
  EXPECT_EQ(task.stiffness_options.sweep_points, 64);
}

TEST(ValidTaskTest, CartesianWaypointsOfATwoLinkArm) {
  json doc = CartesianTask();
  doc["trajectory"]["optimize"]["waypoints"][1]["elbow"] = "down";
  doc["trajectory"]["optimize"]["waypoints"][1].erase("rest");
  const Task task = ParseOk(doc.dump());
  const std::vector<Waypoint>& w = task.optimize_task.waypoints;
  ASSERT_EQ(w.size(), 2u);
  ASSERT_TRUE(w[0].point.has_value());
  EXPECT_FALSE(w[0].q.has_value());
  EXPECT_EQ((*w[0].point)[0], 0.1125);
  EXPECT_EQ((*w[0].point)[1], 0.069);
  EXPECT_EQ(w[0].elbow, Elbow::kUp);
  EXPECT_TRUE(w[0].rest);
  EXPECT_EQ(w[1].elbow, Elbow::kDown);
  EXPECT_FALSE(w[1].rest);  // rest defaults to false
}

TEST(ValidTaskTest, ThreeLinkArmWithPointWaypoints) {
  const Task task = ParseOk(ThreeLinkTask().dump());
  EXPECT_EQ(task.robot.dof(), 3);
  const TrajectoryTask& t = task.optimize_task;
  ASSERT_EQ(t.waypoints.size(), 2u);
  for (const Waypoint& w : t.waypoints) {
    ASSERT_TRUE(w.point.has_value());
    EXPECT_FALSE(w.q.has_value());
  }
  EXPECT_EQ((*t.waypoints[1].point)[1], 0.25);
  ASSERT_EQ(t.joint_limits.size(), 3u);
  EXPECT_EQ(t.joint_limits[2].min, -3.0);
  EXPECT_EQ(t.joint_limits[2].max, 3.0);
}

TEST(ValidTaskTest, OneLinkWaypointsInQ) {
  const Task task = ParseOk(OneLinkTask().dump());
  const std::vector<Waypoint>& w = task.optimize_task.waypoints;
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ((*w[1].q)(0), -0.5);
  EXPECT_TRUE(w[0].rest);
  EXPECT_FALSE(w[1].rest);
}

TEST(ValidTaskTest, OptimizeLimitsAndSolverSettings) {
  json doc = OptimizeTask();
  json& o = doc["trajectory"]["optimize"];
  o["joint_limits"] = json::parse(R"([{"min": -3.2, "max": 3.2}, {"min": -2, "max": 2.5}])");
  o["torque_limit"] = {0.5, nullptr};  // null: no limit
  o["speed_limit"] = {nullptr, 30.0};
  o["harmonics"] = 3;
  o["samples"] = 128.0;  // an integer
  o["solver"] = {{"max_iterations", 50}, {"tolerance", 1e-6}, {"time_limit", 7.5}};
  Task task = ParseOk(doc.dump());
  const TrajectoryTask& t = task.optimize_task;
  ASSERT_EQ(t.joint_limits.size(), 2u);
  EXPECT_EQ(t.joint_limits[1].min, -2.0);
  EXPECT_EQ(t.joint_limits[1].max, 2.5);
  EXPECT_EQ(t.torque_limit, (std::vector<double>{0.5, kInfinity}));
  EXPECT_EQ(t.speed_limit, (std::vector<double>{kInfinity, 30.0}));
  EXPECT_EQ(task.optimize_options.harmonics, 3);
  EXPECT_EQ(task.optimize_options.max_harmonics, 10);
  EXPECT_EQ(task.optimize_options.samples, 128);
  EXPECT_EQ(task.optimize_options.max_iterations, 50);
  EXPECT_EQ(task.optimize_options.tolerance, 1e-6);
  EXPECT_EQ(task.optimize_options.time_limit_s, 7.5);

  // A fixed harmonic count above the default cap raises the cap with it.
  o["harmonics"] = 12;
  task = ParseOk(doc.dump());
  EXPECT_EQ(task.optimize_options.harmonics, 12);
  EXPECT_EQ(task.optimize_options.max_harmonics, 12);
  EXPECT_TRUE(task.optimize_options.Validate().empty());

  o.erase("harmonics");
  o["max_harmonics"] = 4;
  task = ParseOk(doc.dump());
  EXPECT_EQ(task.optimize_options.harmonics, 0);
  EXPECT_EQ(task.optimize_options.max_harmonics, 4);
}

TEST(ValidTaskTest, AgreeingWaypointsAtTheSameTime) {
  json doc = OptimizeTask();
  json& w = doc["trajectory"]["optimize"]["waypoints"];
  w[0]["q"] = {0.0, 0.0};  // the end effector at (0.2, 0)
  w.push_back({{"time", 0.0}, {"q", {0.0, 0.0}}});
  w.push_back({{"time", 0.0}, {"point", {0.2, 0.0}}, {"elbow", "up"}});
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.optimize_task.waypoints.size(), 4u);
}

TEST(ValidTaskTest, JtWithMotorsOnEveryJoint) {
  json doc = ContractTask();
  doc["index"] = "JT";
  EXPECT_EQ(ParseOk(doc.dump()).index, CostIndex::kJT);
  doc["index"] = "J1";
  EXPECT_EQ(ParseOk(doc.dump()).index, CostIndex::kJ1);
}

TEST(ValidTaskTest, NameLimitCountsCharactersNotBytes) {
  json doc = ContractTask();
  std::string name;
  for (int i = 0; i < kMaxNameLength; ++i) name += "\xC3\xA9";  // é, two bytes each
  doc["name"] = name;
  EXPECT_EQ(ParseOk(doc.dump()).name, name);
}

TEST(ValidTaskTest, ParseTaskJsonAgreesWithParseTask) {
  const ParsedTask parsed = ParseTaskJson(ContractTask());
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed.task->robot.dof(), 2);
}

// Every example must be a valid task (cli_solve_test also solves them).
TEST(ValidTaskTest, EveryExampleParses) {
  int count = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    std::stringstream text;
    text << in.rdbuf();
    SCOPED_TRACE(entry.path().string());
    // As the CLI reads it: a URDF robot's file inlined.
    std::string task = text.str();
    ASSERT_FALSE(InlineUrdfFile(&task, entry.path().parent_path().string()).has_value());
    const ParsedTask parsed = ParseTask(task);
    EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->message : "");
    ++count;
  }
  EXPECT_GE(count, 5);
}

}  // namespace
}  // namespace springtune::proto
