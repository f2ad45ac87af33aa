// Valid task documents: the contract's example read field by field, the defaults, samples
// converted to a Fourier series, and every file of examples/.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
using testing::ContractTask;
using testing::kContractExample;
using testing::PeaTask;
using testing::SamplesTask;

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
  EXPECT_EQ(task.arm.plane, Plane::kHorizontal);
  ASSERT_EQ(task.arm.dof(), 2);
  for (const Link& link : task.arm.links) {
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
  EXPECT_TRUE(task.optimize.is_null());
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
  EXPECT_EQ(task.arm.plane, Plane::kVertical);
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

TEST(ValidTaskTest, OptimizeIsKeptRaw) {
  json doc = ContractTask();
  const json optimize = {{"period", 6.283185307179586},
                         {"waypoints", {{{"time", 0.0}, {"q", {1.4, -1.7}}, {"rest", true}}}}};
  doc["trajectory"] = {{"optimize", optimize}};
  const Task task = ParseOk(doc.dump());
  EXPECT_EQ(task.kind, Task::Kind::kOptimize);
  EXPECT_EQ(task.optimize, optimize);
  EXPECT_STREQ(ToString(task.kind), "optimize");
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
  EXPECT_EQ(parsed.task->arm.dof(), 2);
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
    const ParsedTask parsed = ParseTask(text.str());
    EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->message : "");
    ++count;
  }
  EXPECT_GE(count, 5);
}

}  // namespace
}  // namespace springtune::proto
