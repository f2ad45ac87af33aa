// Issue 15 in the wire format: the model an arm announces compared with a job's robot
// (model_check.hpp, planar and URDF, within and beyond the tolerance, the fields named), the
// hello and telemetry fields that carry it, and the dispatch of other springs than the optimal
// ones (driver_protocol.hpp ReadSpringChoice / DispatchFromJob): the reference re-planned for
// them, its predictions those of the result's comparison, the choices a job cannot have refused
// at /springs.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/model_check.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string ExampleText(const std::string& name) {
  std::string text = ReadFile(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  EXPECT_FALSE(InlineUrdfFile(&text, std::string(SPRINGTUNE_SOURCE_DIR) + "/examples"));
  return text;
}

json ModelOf(const json& task) {
  json joints = json::array();
  for (const auto& j : task["actuator"]["joints"]) {
    joints.push_back({{"motor_inertia", j["motor_inertia"]}, {"motor", j["motor"]}});
  }
  return {{"robot", task["robot"]}, {"actuator", {{"joints", joints}}}};
}

std::vector<std::string> Differences(const json& arm_task, const json& job_task,
                                     double tolerance = driver::kDefaultModelTolerance) {
  std::vector<double> inertia;
  json motors = json::array();
  for (const auto& j : job_task["actuator"]["joints"]) {
    inertia.push_back(j["motor_inertia"]);
    motors.push_back(j.value("motor", json()));
  }
  return ModelDifferences(ModelOf(arm_task), job_task["robot"], inertia, motors, tolerance);
}

TEST(ModelCheckTest, APlanarArmOfOtherLinksDiffersFieldByField) {
  const json task = json::parse(ExampleText("table2_sea_j1.json"));
  EXPECT_TRUE(Differences(task, task).empty());
  json other = task;
  other["robot"]["links"][0]["length"] = 0.3;
  other["robot"]["links"][1]["length"] = 0.25;
  const std::vector<std::string> d = Differences(other, task);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "robot/links/0/length (link 1): the arm has 0.3, the job 0.1");
  EXPECT_EQ(d[1], "robot/links/1/length (link 2): the arm has 0.25, the job 0.1");
  const std::string text = DescribeModelDifferences(d, 0.02);
  EXPECT_NE(text.find("tolerance 2 % per parameter"), std::string::npos) << text;
}

TEST(ModelCheckTest, TheToleranceIsRelativePerParameter) {
  const json task = json::parse(ExampleText("table2_sea_j1.json"));
  json close = task;
  close["robot"]["links"][0]["mass"] = 0.45 * 1.019;                 // 1.9 %
  close["actuator"]["joints"][1]["motor_inertia"] = 0.0025 * 0.981;  // 1.9 %
  EXPECT_TRUE(Differences(close, task).empty());
  close["robot"]["links"][0]["mass"] = 0.45 * 1.03;
  const std::vector<std::string> d = Differences(close, task);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].rfind("robot/links/0/mass", 0), 0u) << d[0];
  EXPECT_TRUE(Differences(close, task, 0.05).empty());
  json motor = task;
  motor["actuator"]["joints"][0]["motor"]["gear_ratio"] = 100;
  const std::vector<std::string> m = Differences(motor, task);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0], "actuator/joints/0/motor/gear_ratio (joint 1): the arm has 100, the job 186");
  json plane = task;
  plane["robot"]["plane"] = "vertical";
  EXPECT_EQ(Differences(plane, task).size(), 1u);
}

TEST(ModelCheckTest, UrdfChainsCompareJointByJointAndAPlanarArmIsNoUrdf) {
  const json urdf = json::parse(ExampleText("urdf_three_dof_fourier.json"));
  EXPECT_TRUE(Differences(urdf, urdf).empty());
  json heavier = urdf;
  std::string text = heavier["robot"]["urdf"];
  const std::size_t at = text.rfind("<mass value=\"") + 13;
  const std::size_t end = text.find('"', at);
  text.replace(at, end - at, std::to_string(std::stod(text.substr(at, end - at)) * 1.5));
  heavier["robot"]["urdf"] = text;
  const std::vector<std::string> d = Differences(heavier, urdf);
  ASSERT_FALSE(d.empty());
  EXPECT_NE(d[0].find("mass"), std::string::npos) << d[0];
  EXPECT_NE(d[0].find("joint 3"), std::string::npos) << d[0];  // the last link, from 1

  const json planar = json::parse(ExampleText("urdf_table2_sea_j2.json"));
  const json table2 = json::parse(ExampleText("table2_sea_j2.json"));
  const std::vector<std::string> kind = Differences(table2, planar);
  ASSERT_EQ(kind.size(), 1u);
  EXPECT_EQ(kind[0], "robot: the arm is a planar arm, the job's robot a URDF chain");
}

TEST(ModelCheckTest, TheHelloCarriesTheModelAndTheTelemetryTheReference) {
  const json task = json::parse(ExampleText("table2_sea_j1.json"));
  driver::Hello h;
  h.name = "arm";
  h.joints = 2;
  h.actuator = "sea";
  h.springs = {driver::InstalledSpring{0.2, std::nullopt, false},
               driver::InstalledSpring{0.1, std::nullopt, false}};
  h.model = ModelOf(task);
  h.model_tolerance = 0.05;
  const auto parsed = driver::ParseDriverMessage(driver::Serialize(driver::DriverMessage(h)));
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const auto& back = std::get<driver::Hello>(*parsed.message);
  EXPECT_EQ(back.model, h.model);
  EXPECT_EQ(back.model_tolerance, 0.05);
  // A model of another joint count is the hello's error.
  json three = ModelOf(task);
  three["robot"]["links"].push_back(three["robot"]["links"][0]);
  json wire = json::parse(driver::Serialize(driver::DriverMessage(h)));
  wire["model"] = three;
  const auto bad = driver::ParseDriverMessage(wire.dump());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error->path, "/model/robot/links");

  driver::Telemetry t;
  t.execution = "e1";
  t.t = {0.0, 0.1};
  t.q = t.theta = t.current = t.q_d = t.theta_d = t.tau_d = t.tau = {{1.0, 2.0}};
  const auto tp = driver::ParseDriverMessage(driver::Serialize(driver::DriverMessage(t)));
  ASSERT_TRUE(tp.ok()) << tp.error->message;
  EXPECT_EQ(std::get<driver::Telemetry>(*tp.message).q_d, t.q_d);
  json short_ref = json::parse(driver::Serialize(driver::DriverMessage(t)));
  short_ref["q_d"][0] = {1.0};
  const auto st = driver::ParseDriverMessage(short_ref.dump());
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error->path, "/q_d/0");
}

struct Job {
  json task, result;
};

Job Solve(const std::string& name) {
  Job job;
  const std::string text = ExampleText(name);
  job.task = json::parse(text);
  const ParsedTask parsed = ParseTask(text);
  EXPECT_TRUE(parsed.ok());
  job.result = *SolveTask(*parsed.task).result;
  return job;
}

driver::SpringChoice Choice(const json& value) {
  const auto parsed = driver::ReadSpringChoice(value);
  EXPECT_TRUE(parsed.ok()) << value << ": " << (parsed.ok() ? "" : parsed.error->message);
  return parsed.ok() ? *parsed.message : driver::SpringChoice{};
}

const json& Entry(const json& result, const std::string& label) {
  for (const json& e : result["comparison"]) {
    if (e["label"] == label) return e;
  }
  static const json kNone;
  return kNone;
}

// The comparison's sets: θ_d re-planned (θ = q + f/K for the SEA, q when rigid), the link
// reference q_d the job's own, the predictions those of the result's comparison entry.
TEST(SpringChoiceTest, NamedSetsReplanTheReferenceAndPredictTheComparison) {
  for (const char* example : {"table2_sea_j1.json", "pea_vertical.json",
                              "table3_sea_j2_optimize.json", "urdf_three_dof_fourier.json"}) {
    const Job job = Solve(example);
    const auto optimal = driver::DispatchFromJob(job.task, job.result, "e", "j", 1);
    ASSERT_TRUE(optimal.ok()) << example << ": " << optimal.error->message;
    EXPECT_EQ(optimal.message->spring_set, "optimal");
    for (const char* set : {"rigid", "stiffness_min", "stiffness_max"}) {
      const auto d = driver::DispatchFromJob(job.task, job.result, "e", "j", 1, Choice(set));
      ASSERT_TRUE(d.ok()) << example << " " << set << ": " << d.error->message;
      EXPECT_EQ(d.message->spring_set, set);
      const json& entry = Entry(job.result, set);
      ASSERT_TRUE(entry.is_object()) << set;
      for (const char* index : {"J1", "J2", "JT"}) {
        if (!entry["indices"][index].is_number()) continue;
        const double want = entry["indices"][index];
        EXPECT_NEAR(d.message->predicted[index].get<double>(), want, 1e-7 * std::fabs(want) + 1e-15)
            << example << " " << set << " " << index;
      }
      // The link reference is the job's, whatever the springs.
      for (std::size_t j = 0; j < d.message->q.size(); ++j) {
        for (std::size_t k = 0; k < d.message->q[j].size(); ++k) {
          EXPECT_NEAR(d.message->q[j][k], optimal.message->q[j][k], 1e-9) << example << set;
        }
      }
      const bool pea = job.task["actuator"]["type"] == "pea";
      if (std::string(set) == "rigid" && !pea) {
        EXPECT_TRUE(d.message->springs[0].rigid);
        EXPECT_EQ(d.message->theta, d.message->q);  // no spring: the motor is the link
      }
    }
  }
}

TEST(SpringChoiceTest, CustomSpringsAndTheChoicesAJobCannotHave) {
  const Job job = Solve("table2_sea_j1.json");
  const double k1 = job.result["stiffness"][0], k2 = job.result["stiffness"][1];
  const auto same =
      driver::DispatchFromJob(job.task, job.result, "e", "j", 1, Choice(json::array({k1, k2})));
  ASSERT_TRUE(same.ok());
  const auto optimal = driver::DispatchFromJob(job.task, job.result, "e", "j", 1);
  EXPECT_EQ(same.message->spring_set, "custom");
  EXPECT_NEAR(same.message->predicted["J1"].get<double>(),
              optimal.message->predicted["J1"].get<double>(),
              1e-9 * optimal.message->predicted["J1"].get<double>());
  for (std::size_t k = 0; k < same.message->theta[0].size(); ++k) {
    EXPECT_NEAR(same.message->theta[0][k], optimal.message->theta[0][k], 1e-9);
  }
  const auto catalogue =
      driver::DispatchFromJob(job.task, job.result, "e", "j", 1, Choice("catalogue"));
  ASSERT_TRUE(catalogue.ok()) << catalogue.error->message;
  EXPECT_EQ(catalogue.message->springs[0].stiffness,
            Entry(job.result, "catalogue")["stiffness"][0].get<double>());

  const auto count =
      driver::DispatchFromJob(job.task, job.result, "e", "j", 1, Choice(json::array({k1})));
  ASSERT_FALSE(count.ok());
  EXPECT_EQ(count.error->path, "/springs");
  EXPECT_EQ(count.error->code, "mismatch");
  const Job plain = Solve("table2_sea_j2.json");  // no catalogue
  const auto none =
      driver::DispatchFromJob(plain.task, plain.result, "e", "j", 1, Choice("catalogue"));
  if (!Entry(plain.result, "catalogue").is_object()) {
    ASSERT_FALSE(none.ok());
    EXPECT_EQ(none.error->path, "/springs");
  }
  for (const json& bad : {json("softest"), json(3), json::array(), json::array({-1.0, 1.0}),
                          json::array({"a", 1.0})}) {
    const auto parsed = driver::ReadSpringChoice(bad);
    ASSERT_FALSE(parsed.ok()) << bad;
    EXPECT_EQ(parsed.error->path.rfind("/springs", 0), 0u) << bad;
  }
  const auto pea = driver::DispatchFromJob(job.task, job.result, "e", "j", 1,
                                           Choice(json::array({{{"stiffness", 1.0}}, 1.0})));
  ASSERT_FALSE(pea.ok());
  EXPECT_EQ(pea.error->path, "/springs/0");
}

}  // namespace
}  // namespace springtune::proto
