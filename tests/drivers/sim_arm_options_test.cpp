// The simulated arm's edges: Validate() names the field that is wrong (and SimulateArm returns
// it as data, kInvalidOptions); the model's and the reference's checks throw naming the joint
// and field; telemetry comes at its rate with exact times and the current of the DC motor
// model, and stopping it stops the run; and a malformed result document is refused naming the
// field by its JSON pointer.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "sim_arm_fixtures.hpp"
#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {
namespace {

struct BadOption {
  const char* field;
  std::function<void(SimArmOptions&)> spoil;
};

TEST(SimArmOptions, ValidateNamesTheField) {
  EXPECT_EQ(SimArmOptions{}.Validate(), "");
  EXPECT_EQ(SimArmOptions{}.ValidateFor(2), "");
  const double nan = std::nan("");
  const std::vector<BadOption> cases = {
      {"cycles", [](SimArmOptions& o) { o.cycles = 0; }},
      {"warmup_cycles", [](SimArmOptions& o) { o.warmup_cycles = 3; }},
      {"warmup_cycles", [](SimArmOptions& o) { o.warmup_cycles = -1; }},
      {"steps_per_cycle", [](SimArmOptions& o) { o.steps_per_cycle = 8; }},
      {"step_accuracy", [](SimArmOptions& o) { o.step_accuracy = 0.0; }},
      {"min_steps_per_cycle", [](SimArmOptions& o) { o.min_steps_per_cycle = 1; }},
      {"stiffness_error", [](SimArmOptions& o) { o.stiffness_error = -1.0; }},
      {"stiffness_error", [nan](SimArmOptions& o) { o.stiffness_error = nan; }},
      {"position_noise_std", [](SimArmOptions& o) { o.position_noise_std = -1e-3; }},
      {"velocity_noise_std", [](SimArmOptions& o) { o.velocity_noise_std = INFINITY; }},
      {"coulomb_friction[1]",
       [](SimArmOptions& o) {
         o.coulomb_friction = {0.0, -0.1};
       }},
      {"friction_velocity", [](SimArmOptions& o) { o.friction_velocity = 0.0; }},
      {"bandwidth", [](SimArmOptions& o) { o.bandwidth = -5.0; }},
      {"damping_ratio", [](SimArmOptions& o) { o.damping_ratio = 0.0; }},
      {"kp[0]",
       [nan](SimArmOptions& o) {
         o.kp = {nan, 1.0};
       }},
      {"kd[1]",
       [](SimArmOptions& o) {
         o.kd = {1.0, -1.0};
       }},
      {"telemetry_rate", [](SimArmOptions& o) { o.telemetry_rate = -1.0; }},
  };
  for (const BadOption& c : cases) {
    SimArmOptions o;
    c.spoil(o);
    const std::string message = o.Validate();
    EXPECT_EQ(message.rfind(std::string(c.field) + ":", 0), 0u)
        << "expected the message to start with " << c.field << ", got: " << message;
  }
  SimArmOptions sizes;
  sizes.kp = {1.0, 2.0, 3.0};
  EXPECT_EQ(sizes.Validate(), "");
  EXPECT_EQ(sizes.ValidateFor(2).rfind("kp: expected one value per joint (2)", 0), 0u)
      << sizes.ValidateFor(2);
  sizes.kp.clear();
  sizes.coulomb_friction = {0.1};
  EXPECT_EQ(sizes.ValidateFor(2).rfind("coulomb_friction:", 0), 0u) << sizes.ValidateFor(2);
}

TEST(SimArmOptions, SimulateArmReturnsInvalidOptionsAsData) {
  const fixtures::SolvedExample ex = fixtures::SolveExample("table2_sea_j1.json");
  SimArmOptions o;
  o.kd = {1.0};
  const SimArmSummary s = SimulateArm(ex.setup.model, ex.setup.reference, o);
  EXPECT_EQ(s.status, SimStatus::kInvalidOptions);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message.rfind("kd:", 0), 0u) << s.message;
  EXPECT_NE(s.BriefReport().find("invalid_options: kd:"), std::string::npos) << s.BriefReport();
}

void ExpectThrowNaming(const std::function<void()>& f, const std::string& field) {
  try {
    f();
    ADD_FAILURE() << "expected std::invalid_argument naming " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(SimArmModel, ValidateThrowsNamingTheJointAndField) {
  const fixtures::SolvedExample ex = fixtures::SolveExample("table2_sea_j1.json");
  EXPECT_NO_THROW(ex.setup.model.Validate());
  SimArmModel m = ex.setup.model;
  m.joints[1].motor_inertia = -1.0;
  ExpectThrowNaming([&] { m.Validate(); }, "joints[1].motor_inertia");
  m = ex.setup.model;
  m.joints[0].spring.stiffness = 0.0;
  ExpectThrowNaming([&] { m.Validate(); }, "joints[0].spring.stiffness");
  m = ex.setup.model;
  m.joints[1].motor->torque_constant = 0.0;
  ExpectThrowNaming([&] { m.Validate(); }, "joints[1].motor.torque_constant");
  m = ex.setup.model;
  m.type = ActuatorType::kPea;
  m.joints[0].spring.preload = std::nan("");
  ExpectThrowNaming([&] { m.Validate(); }, "joints[0].spring.preload");
  m = ex.setup.model;
  m.joints.pop_back();
  ExpectThrowNaming([&] { SimulateArm(m, ex.setup.reference); }, "one joint per link");

  ArmReference r = ex.setup.reference;
  r.waypoints.push_back({r.period, Eigen::Vector3d::Zero()});
  ExpectThrowNaming([&] { SimulateArm(ex.setup.model, r); }, "waypoints[0].time");
}

TEST(SimArmTelemetry, StreamsAtItsRateAndStopsWhenAsked) {
  const fixtures::SolvedExample ex = fixtures::SolveExample("table2_sea_j1.json");
  SimArmOptions o;
  o.telemetry_rate = 50.0;
  std::vector<TelemetrySample> samples;
  const SimArmSummary s =
      SimulateArm(ex.setup.model, ex.setup.reference, o, [&](const TelemetrySample& sample) {
        samples.push_back(sample);
        return true;
      });
  ASSERT_TRUE(s.ok()) << s.BriefReport();
  EXPECT_EQ(s.cycles, 3);
  EXPECT_EQ(s.measured_cycles, 2);
  const double duration = o.cycles * ex.setup.reference.period;
  ASSERT_EQ(static_cast<int>(samples.size()), static_cast<int>(std::ceil(duration * 50.0)));
  const MotorModel& motor = *ex.setup.model.joints[0].motor;
  ReferencePoint point;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const TelemetrySample& sample = samples[i];
    EXPECT_DOUBLE_EQ(sample.t, i / 50.0);
    EXPECT_EQ(sample.cycle, static_cast<int>(sample.t / ex.setup.reference.period));
    // The ideal arm is on its reference at the sample's exact time, between grid points.
    EvaluateReference(ex.setup.reference, sample.t, &point);
    EXPECT_NEAR(sample.q(1), point.q(1), 1e-9);
    EXPECT_NEAR(sample.theta(0), point.theta(0), 1e-9);
    EXPECT_NEAR(sample.torque(0), point.tau(0), 1e-6);
    EXPECT_NEAR(sample.current(0), sample.torque(0) / (motor.gear_ratio * motor.torque_constant),
                1e-15);
  }

  int seen = 0;
  const SimArmSummary stopped = SimulateArm(ex.setup.model, ex.setup.reference, o,
                                            [&](const TelemetrySample&) { return ++seen < 10; });
  EXPECT_EQ(stopped.status, SimStatus::kStopped);
  EXPECT_EQ(seen, 10);
  EXPECT_EQ(stopped.measured_cycles, 0);
  EXPECT_EQ(stopped.cycles, 0);  // 10 samples at 50 Hz: stopped inside the first period
  EXPECT_NE(stopped.BriefReport().find("stopped"), std::string::npos);
}

TEST(SimSetupFromResult, RefusesAMalformedDocumentNamingTheField) {
  const fixtures::SolvedExample ex = fixtures::SolveExample("table2_sea_j1.json");
  nlohmann::json doc = ex.result;
  doc.erase("stiffness");
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/stiffness", 0), 0u);
  doc = ex.result;
  doc["stiffness"][1] = "stiff";
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/stiffness/1", 0), 0u);
  doc = ex.result;
  doc["trajectory"]["theta"][1].erase(3);
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/trajectory/theta/1", 0), 0u)
      << SimSetupFromResult(ex.task, doc).error;
  doc = ex.result;
  doc["trajectory"]["tau"][0][7] = nullptr;
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/trajectory/tau/0/7", 0), 0u);
  // A renamed member is named (issue 19: the result reader proto shares with the dispatch).
  doc = ex.result;
  doc["actuator_type"] = doc["actuator"];
  doc.erase("actuator");
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/actuator", 0), 0u)
      << SimSetupFromResult(ex.task, doc).error;
  doc = ex.result;
  doc["actuator"] = "pea";
  EXPECT_EQ(SimSetupFromResult(ex.task, doc).error.rfind("/actuator", 0), 0u)
      << SimSetupFromResult(ex.task, doc).error;
  doc = ex.result;
  doc["stiffness"][0] = nullptr;  // rigid SEA joint: accepted, driven directly
  const SimSetupOutcome rigid = SimSetupFromResult(ex.task, doc);
  ASSERT_TRUE(rigid.ok()) << rigid.error;
  EXPECT_FALSE(rigid.setup->model.series(0));
  EXPECT_TRUE(rigid.setup->model.series(1));
}

}  // namespace
}  // namespace springtune::drivers
