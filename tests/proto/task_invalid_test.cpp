// Invalid task documents, one table row each: what is wrong, the error code and the JSON
// pointer the parser must answer with. Every row starts from a valid document (the contract's
// example or a variant) and breaks exactly one thing, so a row that passes for the wrong reason
// (an earlier, unrelated error) fails on its path.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
using testing::CartesianTask;
using testing::ContractTask;
using testing::OneLinkTask;
using testing::OptimizeTask;
using testing::PeaTask;
using testing::SamplesTask;
using testing::ThreeLinkTask;

struct InvalidCase {
  const char* name;
  std::function<std::string()> text;
  const char* code;
  const char* path;
};

// The document after `edit`, as text.
std::function<std::string()> Edit(std::function<json()> base, std::function<void(json&)> edit) {
  return [base, edit] {
    json task = base();
    edit(task);
    return task.dump();
  };
}

std::function<std::string()> EditContract(std::function<void(json&)> edit) {
  return Edit(ContractTask, std::move(edit));
}

// The document after `edit`, with the string "@LITERAL@" replaced by raw JSON text (for
// literals nlohmann would not produce, such as 1e999).
std::function<std::string()> WithLiteral(std::function<json()> base,
                                         std::function<void(json&)> edit, std::string literal) {
  return [base, edit, literal] {
    json task = base();
    edit(task);
    std::string text = task.dump();
    const std::string marker = "\"@LITERAL@\"";
    text.replace(text.find(marker), marker.size(), literal);
    return text;
  };
}

std::function<std::string()> Raw(std::string text) {
  return [text] { return text; };
}

json& Link(json& t, int j) { return t["robot"]["links"][j]; }
json& Joint(json& t, int j) { return t["actuator"]["joints"][j]; }
json& FourierJoint(json& t, int j) { return t["trajectory"]["fourier"]["joints"][j]; }
json& Samples(json& t) { return t["trajectory"]["samples"]; }
json& Optimize(json& t) { return t["trajectory"]["optimize"]; }
json& Waypoint(json& t, int i) { return Optimize(t)["waypoints"][i]; }

std::function<std::string()> EditOptimize(std::function<void(json&)> edit) {
  return Edit(OptimizeTask, std::move(edit));
}

json Numbers(std::size_t n, double value) { return json(std::vector<double>(n, value)); }

const std::vector<InvalidCase>& Cases() {
  static const std::vector<InvalidCase> cases = {
      // Malformed text and wrong document types.
      {"MalformedJson", Raw(R"({"robot": {"plane": "horizontal",)"), "parse_error", ""},
      {"EmptyText", Raw(""), "parse_error", ""},
      {"TrailingGarbage", [] { return ContractTask().dump() + " }"; }, "parse_error", ""},
      {"InvalidUtf8", Raw("{\"name\": \"\xff\"}"), "parse_error", ""},
      {"DocumentIsArray", Raw("[1, 2, 3]"), "type_error", ""},
      {"RobotIsString", EditContract([](json& t) { t["robot"] = "two-link"; }), "type_error",
       "/robot"},
      {"PlaneIsNumber", EditContract([](json& t) { t["robot"]["plane"] = 1; }), "type_error",
       "/robot/plane"},
      {"PlaneUnknown", EditContract([](json& t) { t["robot"]["plane"] = "diagonal"; }),
       "invalid_value", "/robot/plane"},
      {"LinksIsObject", EditContract([](json& t) { t["robot"]["links"] = json::object(); }),
       "type_error", "/robot/links"},
      {"LengthIsString", EditContract([](json& t) { Link(t, 0)["length"] = "0.1"; }), "type_error",
       "/robot/links/0/length"},
      {"MassIsNull", EditContract([](json& t) { Link(t, 1)["mass"] = nullptr; }), "type_error",
       "/robot/links/1/mass"},
      {"DampingIsBoolean", EditContract([](json& t) { Link(t, 0)["damping"] = true; }),
       "type_error", "/robot/links/0/damping"},
      {"StiffnessMaxIsString",
       EditContract([](json& t) { Joint(t, 0)["stiffness"]["max"] = "inf"; }), "type_error",
       "/actuator/joints/0/stiffness/max"},
      {"IndexIsNumber", EditContract([](json& t) { t["index"] = 2; }), "type_error", "/index"},
      {"IndexUnknown", EditContract([](json& t) { t["index"] = "J3"; }), "invalid_value", "/index"},
      {"ActuatorTypeUnknown", EditContract([](json& t) { t["actuator"]["type"] = "rigid"; }),
       "invalid_value", "/actuator/type"},
      {"OptimizeIsArray", EditContract([](json& t) {
         t["trajectory"] = {{"optimize", json::array()}};
       }),
       "type_error", "/trajectory/optimize"},
      {"NameIsNumber", EditContract([](json& t) { t["name"] = 7; }), "type_error", "/name"},

      // Unknown fields: typos must not fall back to defaults.
      {"TypoLenght", EditContract([](json& t) {
         Link(t, 0)["lenght"] = Link(t, 0)["length"];
         Link(t, 0).erase("length");
       }),
       "unknown_field", "/robot/links/0/lenght"},
      {"TypoTopLevel", EditContract([](json& t) {
         t["outptu"] = {{"samples", 10}};
       }),
       "unknown_field", "/outptu"},
      {"TypoInMotor", EditContract([](json& t) { Joint(t, 1)["motor"]["resistence"] = 3.69; }),
       "unknown_field", "/actuator/joints/1/motor/resistence"},
      {"TypoInOutput", EditContract([](json& t) { t["output"]["sample"] = 64; }), "unknown_field",
       "/output/sample"},
      {"UnknownKeyIsEscaped", EditContract([](json& t) { t["robot"]["a/b~c"] = 1; }),
       "unknown_field", "/robot/a~1b~0c"},
      {"UnknownInFourierJoint", EditContract([](json& t) { FourierJoint(t, 1)["phase"] = 0.5; }),
       "unknown_field", "/trajectory/fourier/joints/1/phase"},

      // Missing required fields.
      {"MissingRobot", EditContract([](json& t) { t.erase("robot"); }), "missing_field", "/robot"},
      {"MissingMass", EditContract([](json& t) { Link(t, 0).erase("mass"); }), "missing_field",
       "/robot/links/0/mass"},
      {"MissingIndex", EditContract([](json& t) { t.erase("index"); }), "missing_field", "/index"},
      {"MissingStiffnessMin", EditContract([](json& t) { Joint(t, 0)["stiffness"].erase("min"); }),
       "missing_field", "/actuator/joints/0/stiffness/min"},
      {"MissingTorqueConstant",
       EditContract([](json& t) { Joint(t, 0)["motor"].erase("torque_constant"); }),
       "missing_field", "/actuator/joints/0/motor/torque_constant"},
      {"MissingPeriod", EditContract([](json& t) { t["trajectory"]["fourier"].erase("period"); }),
       "missing_field", "/trajectory/fourier/period"},
      {"JtWithoutMotor", EditContract([](json& t) {
         t["index"] = "JT";
         Joint(t, 1).erase("motor");
       }),
       "missing_field", "/actuator/joints/1/motor"},
      {"NoTrajectoryKind", EditContract([](json& t) { t["trajectory"] = json::object(); }),
       "missing_field", "/trajectory"},

      // Values out of range, not finite, or inconsistent.
      {"InfiniteMass",
       WithLiteral(
           ContractTask, [](json& t) { Link(t, 1)["mass"] = "@LITERAL@"; }, "1e999"),
       "invalid_value", "/robot/links/1/mass"},
      {"InfiniteSample",
       WithLiteral([] { return SamplesTask(); },
                   [](json& t) { Samples(t)["q"][1][5] = "@LITERAL@"; }, "-1e999"),
       "invalid_value", "/trajectory/samples/q/1/5"},
      {"InfinitePeriod",
       WithLiteral(
           ContractTask, [](json& t) { t["trajectory"]["fourier"]["period"] = "@LITERAL@"; },
           "1E+400"),
       "invalid_value", "/trajectory/fourier/period"},
      {"NegativeLength", EditContract([](json& t) { Link(t, 0)["length"] = -0.1; }),
       "invalid_value", "/robot/links/0/length"},
      {"ZeroLength", EditContract([](json& t) { Link(t, 1)["length"] = 0; }), "invalid_value",
       "/robot/links/1/length"},
      {"NegativeMass", EditContract([](json& t) { Link(t, 1)["mass"] = -0.2; }), "invalid_value",
       "/robot/links/1/mass"},
      {"NegativeInertia", EditContract([](json& t) { Link(t, 0)["inertia"] = -1e-4; }),
       "invalid_value", "/robot/links/0/inertia"},
      {"NegativeDamping", EditContract([](json& t) { Link(t, 1)["damping"] = -0.01; }),
       "invalid_value", "/robot/links/1/damping"},
      {"NegativeMotorInertia", EditContract([](json& t) { Joint(t, 0)["motor_inertia"] = -0.01; }),
       "invalid_value", "/actuator/joints/0/motor_inertia"},
      {"StiffnessMinAboveMax", EditContract([](json& t) {
         Joint(t, 1)["stiffness"] = {{"min", 0.9}, {"max", 0.82}};
       }),
       "invalid_value", "/actuator/joints/1/stiffness/max"},
      {"SeaStiffnessMinZero", EditContract([](json& t) { Joint(t, 0)["stiffness"]["min"] = 0.0; }),
       "invalid_value", "/actuator/joints/0/stiffness/min"},
      {"SeaStiffnessMinNegative",
       EditContract([](json& t) { Joint(t, 1)["stiffness"]["min"] = -0.05; }), "invalid_value",
       "/actuator/joints/1/stiffness/min"},
      {"PeaStiffnessMinNegative",
       Edit(PeaTask, [](json& t) { Joint(t, 0)["stiffness"]["min"] = -1.0; }), "invalid_value",
       "/actuator/joints/0/stiffness/min"},
      {"SeaCatalogueZero", EditContract([](json& t) {
         Joint(t, 0)["stiffness"]["catalogue"] = {0.1, 0.2, 0.0};
       }),
       "invalid_value", "/actuator/joints/0/stiffness/catalogue/2"},
      {"CatalogueEmpty",
       EditContract([](json& t) { Joint(t, 0)["stiffness"]["catalogue"] = json::array(); }),
       "invalid_value", "/actuator/joints/0/stiffness/catalogue"},
      {"RecoveryAboveOne", EditContract([](json& t) { Joint(t, 0)["motor"]["recovery"] = 1.5; }),
       "invalid_value", "/actuator/joints/0/motor/recovery"},
      {"RecoveryNegative", EditContract([](json& t) { Joint(t, 1)["motor"]["recovery"] = -0.1; }),
       "invalid_value", "/actuator/joints/1/motor/recovery"},
      {"TorqueConstantZero",
       EditContract([](json& t) { Joint(t, 1)["motor"]["torque_constant"] = 0; }), "invalid_value",
       "/actuator/joints/1/motor/torque_constant"},
      {"PreloadOnSea", EditContract([](json& t) {
         Joint(t, 0)["preload"] = {{"min", -1.0}, {"max", 1.0}};
       }),
       "invalid_value", "/actuator/joints/0/preload"},
      {"PreloadMinAboveMax",
       Edit(PeaTask,
            [](json& t) {
              Joint(t, 1)["preload"] = {{"min", 1.0}, {"max", -1.0}};
            }),
       "invalid_value", "/actuator/joints/1/preload/max"},
      {"PeaWithoutPreload", Edit(PeaTask, [](json& t) { Joint(t, 1).erase("preload"); }),
       "missing_field", "/actuator/joints/1/preload"},
      {"PeaPreloadWithoutMin",
       Edit(PeaTask,
            [](json& t) {
              Joint(t, 0)["preload"] = {{"max", 1.0}};
            }),
       "missing_field", "/actuator/joints/0/preload/min"},
      {"PeriodZero", EditContract([](json& t) { t["trajectory"]["fourier"]["period"] = 0; }),
       "invalid_value", "/trajectory/fourier/period"},
      {"PeriodNegativeSamples",
       Edit([] { return SamplesTask(); }, [](json& t) { Samples(t)["period"] = -1.0; }),
       "invalid_value", "/trajectory/samples/period"},
      {"NoLinks", EditContract([](json& t) { t["robot"]["links"] = json::array(); }),
       "invalid_value", "/robot/links"},
      {"TwoTrajectoryKinds", EditContract([](json& t) {
         t["trajectory"]["samples"] = SamplesTask()["trajectory"]["samples"];
       }),
       "invalid_value", "/trajectory"},
      {"OutputSamplesTooFew", EditContract([](json& t) { t["output"]["samples"] = 1; }),
       "invalid_value", "/output/samples"},
      {"OutputSamplesHuge", EditContract([](json& t) { t["output"]["samples"] = 1e20; }),
       "invalid_value", "/output/samples"},
      {"SweepPointsNegative", EditContract([](json& t) { t["output"]["sweep_points"] = -1; }),
       "invalid_value", "/output/sweep_points"},
      {"IntegrationSamplesTooFew", EditContract([](json& t) {
         t["integration"] = {{"samples", 8}};
       }),
       "invalid_value", "/integration/samples"},
      {"ToleranceTooLoose", EditContract([](json& t) {
         t["integration"] = {{"tolerance", 0.1}};
       }),
       "invalid_value", "/integration/tolerance"},

      // Integers that are not integers.
      {"OutputSamplesFraction", EditContract([](json& t) { t["output"]["samples"] = 2.5; }),
       "type_error", "/output/samples"},
      {"IntegrationSamplesFraction", EditContract([](json& t) {
         t["integration"] = {{"samples", 64.5}};
       }),
       "type_error", "/integration/samples"},
      {"MaxHarmonicFraction",
       Edit([] { return SamplesTask(); }, [](json& t) { Samples(t)["max_harmonic"] = 1.5; }),
       "type_error", "/trajectory/samples/max_harmonic"},

      // Counts that disagree.
      {"ActuatorJointCount", EditContract([](json& t) { t["actuator"]["joints"].erase(1); }),
       "mismatch", "/actuator/joints"},
      {"FourierJointCount", EditContract([](json& t) {
         t["trajectory"]["fourier"]["joints"].push_back(FourierJoint(t, 0));
       }),
       "mismatch", "/trajectory/fourier/joints"},
      {"SamplesJointCount",
       Edit([] { return SamplesTask(); }, [](json& t) { Samples(t)["q"].erase(0); }), "mismatch",
       "/trajectory/samples/q"},
      {"SamplesNonUniform",
       Edit([] { return SamplesTask(); }, [](json& t) { Samples(t)["q"][1].erase(3); }), "mismatch",
       "/trajectory/samples/q/1"},
      {"CosSinLengths", EditContract([](json& t) {
         FourierJoint(t, 1)["sin"] = {0.0, 0.1};
       }),
       "mismatch", "/trajectory/fourier/joints/1/sin"},

      // Samples.
      {"SamplesEmpty",
       Edit([] { return SamplesTask(); },
            [](json& t) {
              Samples(t)["q"] = {json::array(), json::array()};
            }),
       "invalid_value", "/trajectory/samples/q/0"},
      {"SamplesTooFew", Edit([] { return SamplesTask(2); }, [](json&) {}), "invalid_value",
       "/trajectory/samples/q/0"},
      {"MaxHarmonicTooHigh",  // 8 samples resolve harmonics up to 3
       Edit([] { return SamplesTask(8); }, [](json& t) { Samples(t)["max_harmonic"] = 4; }),
       "out_of_range", "/trajectory/samples/max_harmonic"},
      {"MaxHarmonicZero",
       Edit([] { return SamplesTask(8); }, [](json& t) { Samples(t)["max_harmonic"] = 0; }),
       "out_of_range", "/trajectory/samples/max_harmonic"},

      // trajectory.optimize: the co-optimisation's waypoints, limits and solver settings.
      {"OptimizeMissingPeriod", EditOptimize([](json& t) { Optimize(t).erase("period"); }),
       "missing_field", "/trajectory/optimize/period"},
      {"OptimizePeriodZero", EditOptimize([](json& t) { Optimize(t)["period"] = 0.0; }),
       "invalid_value", "/trajectory/optimize/period"},
      {"OptimizeTypo", EditOptimize([](json& t) {
         Optimize(t)["waypoint"] = Optimize(t)["waypoints"];
         Optimize(t).erase("waypoints");
       }),
       "unknown_field", "/trajectory/optimize/waypoint"},
      {"OptimizeMissingWaypoints", EditOptimize([](json& t) { Optimize(t).erase("waypoints"); }),
       "missing_field", "/trajectory/optimize/waypoints"},
      {"OptimizeNoWaypoints",
       EditOptimize([](json& t) { Optimize(t)["waypoints"] = json::array(); }), "invalid_value",
       "/trajectory/optimize/waypoints"},
      {"OptimizeTooManyWaypoints", EditOptimize([](json& t) {
         json many = json::array();
         for (int i = 0; i <= kMaxWaypoints; ++i) {
           many.push_back({{"time", 0.05 * i}, {"q", {1.0, 0.01 * i}}});
         }
         Optimize(t)["waypoints"] = many;
       }),
       "too_large", "/trajectory/optimize/waypoints"},
      {"WaypointIsNumber", EditOptimize([](json& t) { Waypoint(t, 1) = 3.14; }), "type_error",
       "/trajectory/optimize/waypoints/1"},
      {"WaypointMissingTime", EditOptimize([](json& t) { Waypoint(t, 0).erase("time"); }),
       "missing_field", "/trajectory/optimize/waypoints/0/time"},
      {"WaypointTimeAtPeriod",
       EditOptimize([](json& t) { Waypoint(t, 1)["time"] = 6.283185307179586; }), "invalid_value",
       "/trajectory/optimize/waypoints/1/time"},
      {"WaypointTimeNegative", EditOptimize([](json& t) { Waypoint(t, 0)["time"] = -0.1; }),
       "invalid_value", "/trajectory/optimize/waypoints/0/time"},
      {"WaypointWithoutPosition", EditOptimize([](json& t) { Waypoint(t, 0).erase("q"); }),
       "missing_field", "/trajectory/optimize/waypoints/0"},
      {"WaypointQWrongLength", EditOptimize([](json& t) { Waypoint(t, 0)["q"] = {1.4}; }),
       "mismatch", "/trajectory/optimize/waypoints/0/q"},
      {"WaypointQNotFinite",
       WithLiteral(
           OptimizeTask, [](json& t) { Waypoint(t, 1)["q"][0] = "@LITERAL@"; }, "1e999"),
       "invalid_value", "/trajectory/optimize/waypoints/1/q/0"},
      {"WaypointQIsString", EditOptimize([](json& t) { Waypoint(t, 1)["q"][1] = "1.7"; }),
       "type_error", "/trajectory/optimize/waypoints/1/q/1"},
      {"WaypointQAndPoint", EditOptimize([](json& t) {
         Waypoint(t, 0)["point"] = {0.1125, 0.069};
       }),
       "invalid_value", "/trajectory/optimize/waypoints/0"},
      {"WaypointElbowMissing", Edit(CartesianTask, [](json& t) { Waypoint(t, 0).erase("elbow"); }),
       "missing_field", "/trajectory/optimize/waypoints/0/elbow"},
      {"WaypointElbowUnknown",
       Edit(CartesianTask, [](json& t) { Waypoint(t, 1)["elbow"] = "left"; }), "invalid_value",
       "/trajectory/optimize/waypoints/1/elbow"},
      {"WaypointElbowWithQ", EditOptimize([](json& t) { Waypoint(t, 0)["elbow"] = "up"; }),
       "invalid_value", "/trajectory/optimize/waypoints/0/elbow"},
      {"WaypointElbowOnThreeLinks",
       Edit(ThreeLinkTask, [](json& t) { Waypoint(t, 0)["elbow"] = "down"; }), "invalid_value",
       "/trajectory/optimize/waypoints/0/elbow"},
      {"WaypointPointOnOneLink",
       Edit(OneLinkTask,
            [](json& t) {
              Waypoint(t, 0).erase("q");
              Waypoint(t, 0)["point"] = {0.1, 0.0};
            }),
       "invalid_value", "/trajectory/optimize/waypoints/0/point"},
      {"WaypointPointOfOneNumber",
       Edit(CartesianTask, [](json& t) { Waypoint(t, 0)["point"] = {0.1}; }), "invalid_value",
       "/trajectory/optimize/waypoints/0/point"},
      {"WaypointRestIsString", EditOptimize([](json& t) { Waypoint(t, 0)["rest"] = "yes"; }),
       "type_error", "/trajectory/optimize/waypoints/0/rest"},
      {"WaypointUnknownField", EditOptimize([](json& t) { Waypoint(t, 1)["velocity"] = 0.0; }),
       "unknown_field", "/trajectory/optimize/waypoints/1/velocity"},
      {"ContradictoryWaypoints", EditOptimize([](json& t) { Waypoint(t, 1)["time"] = 0.0; }),
       "invalid_value", "/trajectory/optimize/waypoints/1/time"},
      {"ContradictoryElbows",
       Edit(CartesianTask,
            [](json& t) {
              json again = Waypoint(t, 0);
              again["elbow"] = "down";
              Optimize(t)["waypoints"].push_back(again);
            }),
       "invalid_value", "/trajectory/optimize/waypoints/2/time"},
      {"ContradictoryPointAndQ", EditOptimize([](json& t) {
         Optimize(t)["waypoints"].push_back(
             {{"time", 0.0}, {"point", {0.0, 0.15}}, {"elbow", "up"}});
       }),
       "invalid_value", "/trajectory/optimize/waypoints/2/time"},
      {"JointLimitsMinAboveMax", EditOptimize([](json& t) {
         Optimize(t)["joint_limits"] = {{{"min", -3.0}, {"max", 3.0}},
                                        {{"min", 2.0}, {"max", 2.0}}};
       }),
       "invalid_value", "/trajectory/optimize/joint_limits/1/max"},
      {"JointLimitsCount", EditOptimize([](json& t) {
         Optimize(t)["joint_limits"] = {{{"min", -3.0}, {"max", 3.0}}};
       }),
       "mismatch", "/trajectory/optimize/joint_limits"},
      {"JointLimitWithoutMax", EditOptimize([](json& t) {
         Optimize(t)["joint_limits"] = {{{"min", -3.0}, {"max", 3.0}}, {{"min", -3.0}}};
       }),
       "missing_field", "/trajectory/optimize/joint_limits/1/max"},
      {"TorqueLimitZero", EditOptimize([](json& t) {
         Optimize(t)["torque_limit"] = {0.0, 1.0};
       }),
       "invalid_value", "/trajectory/optimize/torque_limit/0"},
      {"TorqueLimitCount", EditOptimize([](json& t) { Optimize(t)["torque_limit"] = {1.0}; }),
       "mismatch", "/trajectory/optimize/torque_limit"},
      {"SpeedLimitNegative", EditOptimize([](json& t) {
         Optimize(t)["speed_limit"] = {nullptr, -2.0};
       }),
       "invalid_value", "/trajectory/optimize/speed_limit/1"},
      {"HarmonicsZero", EditOptimize([](json& t) { Optimize(t)["harmonics"] = 0; }),
       "invalid_value", "/trajectory/optimize/harmonics"},
      {"HarmonicsAboveTheLimit",
       EditOptimize([](json& t) { Optimize(t)["harmonics"] = kMaxOptimizeHarmonics + 1; }),
       "too_large", "/trajectory/optimize/harmonics"},
      {"HarmonicsFraction", EditOptimize([](json& t) { Optimize(t)["harmonics"] = 2.5; }),
       "type_error", "/trajectory/optimize/harmonics"},
      {"MaxHarmonicsBelowHarmonics", EditOptimize([](json& t) {
         Optimize(t)["harmonics"] = 5;
         Optimize(t)["max_harmonics"] = 3;
       }),
       "invalid_value", "/trajectory/optimize/max_harmonics"},
      {"MaxHarmonicsAboveTheLimit",
       EditOptimize([](json& t) { Optimize(t)["max_harmonics"] = 51; }), "too_large",
       "/trajectory/optimize/max_harmonics"},
      {"OptimizeSamplesTooFew", EditOptimize([](json& t) { Optimize(t)["samples"] = 8; }),
       "invalid_value", "/trajectory/optimize/samples"},
      {"SolverIsArray", EditOptimize([](json& t) { Optimize(t)["solver"] = json::array(); }),
       "type_error", "/trajectory/optimize/solver"},
      {"SolverToleranceOne", EditOptimize([](json& t) {
         Optimize(t)["solver"] = {{"tolerance", 1}};
       }),
       "invalid_value", "/trajectory/optimize/solver/tolerance"},
      {"SolverMaxIterationsZero", EditOptimize([](json& t) {
         Optimize(t)["solver"] = {{"max_iterations", 0}};
       }),
       "invalid_value", "/trajectory/optimize/solver/max_iterations"},
      {"SolverTimeLimitAboveADay", EditOptimize([](json& t) {
         Optimize(t)["solver"] = {{"time_limit", 86401}};
       }),
       "invalid_value", "/trajectory/optimize/solver/time_limit"},
      {"SolverTypo", EditOptimize([](json& t) {
         Optimize(t)["solver"] = {{"max_iter", 10}};
       }),
       "unknown_field", "/trajectory/optimize/solver/max_iter"},

      // Absurd sizes.
      {"TooManyLinks", EditContract([](json& t) {
         for (int i = 0; i < 31; ++i) t["robot"]["links"].push_back(Link(t, 0));
       }),
       "too_large", "/robot/links"},
      {"TooManyHarmonics", EditContract([](json& t) {
         FourierJoint(t, 0)["cos"] = Numbers(201, 0.0);
         FourierJoint(t, 0)["sin"] = Numbers(201, 0.0);
       }),
       "too_large", "/trajectory/fourier/joints/0/cos"},
      {"TooManySamples",
       Edit([] { return SamplesTask(); },
            [](json& t) {
              Samples(t)["q"] = {Numbers(kMaxSamples + 1, 0.5), Numbers(kMaxSamples + 1, 0.5)};
            }),
       "too_large", "/trajectory/samples/q/0"},
      {"MaxHarmonicAboveTheLimit",
       Edit([] { return SamplesTask(kMaxHarmonics * 2 + 3); },
            [](json& t) { Samples(t)["max_harmonic"] = kMaxHarmonics + 1; }),
       "too_large", "/trajectory/samples/max_harmonic"},
      {"CatalogueTooLong",
       EditContract([](json& t) { Joint(t, 0)["stiffness"]["catalogue"] = Numbers(101, 0.1); }),
       "too_large", "/actuator/joints/0/stiffness/catalogue"},
      {"NameTooLong", EditContract([](json& t) { t["name"] = std::string(201, 'x'); }), "too_large",
       "/name"},
      {"NameWithNul", EditContract([](json& t) { t["name"] = std::string("lab\0run", 7); }),
       "invalid_value", "/name"},
      {"NameWithNewline", EditContract([](json& t) { t["name"] = "lab\nrun"; }), "invalid_value",
       "/name"},
      // Physically absurd values (issue 18: each held a worker for minutes).
      {"AmplitudeAbsurd", EditContract([](json& t) { FourierJoint(t, 0)["cos"][0] = 1e10; }),
       "invalid_value", "/trajectory/fourier/joints/0/cos/0"},
      {"OffsetAbsurd", EditContract([](json& t) { FourierJoint(t, 1)["offset"] = 1e6; }),
       "invalid_value", "/trajectory/fourier/joints/1/offset"},
      {"SampleAbsurd",
       Edit([] { return SamplesTask(); },
            [](json& t) { Samples(t)["q"][1][3] = 18446744073709551616.0; }),
       "invalid_value", "/trajectory/samples/q/1/3"},
      {"DampingAbsurd", EditContract([](json& t) { Link(t, 0)["damping"] = 1e98; }),
       "invalid_value", "/robot/links/0/damping"},
      {"ComAbsurd", EditContract([](json& t) { Link(t, 1)["com"] = 2147483648.0; }),
       "invalid_value", "/robot/links/1/com"},
      {"LengthAbsurd", EditContract([](json& t) { Link(t, 0)["length"] = 1e4; }), "invalid_value",
       "/robot/links/0/length"},
      {"MassAbsurd", EditContract([](json& t) { Link(t, 0)["mass"] = 1e9; }), "invalid_value",
       "/robot/links/0/mass"},
      {"InertiaAbsurd", EditContract([](json& t) { Link(t, 0)["inertia"] = 1e9; }), "invalid_value",
       "/robot/links/0/inertia"},
      {"MotorInertiaAbsurd", EditContract([](json& t) { Joint(t, 0)["motor_inertia"] = 1e9; }),
       "invalid_value", "/actuator/joints/0/motor_inertia"},
      {"StiffnessAbsurd", EditContract([](json& t) { Joint(t, 1)["stiffness"]["max"] = 1e20; }),
       "invalid_value", "/actuator/joints/1/stiffness/max"},
      {"GearRatioAbsurd", EditContract([](json& t) { Joint(t, 0)["motor"]["gear_ratio"] = 1e9; }),
       "invalid_value", "/actuator/joints/0/motor/gear_ratio"},
      // Issue 18's solve fuzzer: jt_high_gear_optimize.json with joint 2's resistance 0 left the
      // JT-optimal spring undetermined (no copper term), and its grid doubled to the largest.
      {"ResistanceZero", EditContract([](json& t) { Joint(t, 1)["motor"]["resistance"] = 0; }),
       "invalid_value", "/actuator/joints/1/motor/resistance"},
      {"ResistanceBelowItsLeast",
       EditContract([](json& t) { Joint(t, 0)["motor"]["resistance"] = 3.69e-12; }),
       "invalid_value", "/actuator/joints/0/motor/resistance"},
      {"PeriodTooShort", EditContract([](json& t) { t["trajectory"]["fourier"]["period"] = 1e-9; }),
       "invalid_value", "/trajectory/fourier/period"},
      {"WaypointQAbsurd", EditOptimize([](json& t) { Waypoint(t, 1)["q"][0] = 1.6e6; }),
       "invalid_value", "/trajectory/optimize/waypoints/1/q/0"},
  };
  return cases;
}

// gtest prints parameters on failure; the row's name says which one it was.
void PrintTo(const InvalidCase& c, std::ostream* os) { *os << c.name; }

class InvalidTaskTest : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(InvalidTaskTest, AnswersWithCodeAndPath) {
  const InvalidCase& c = GetParam();
  const ParsedTask parsed = ParseTask(c.text());
  ASSERT_FALSE(parsed.ok()) << "parsed although " << c.name;
  ASSERT_TRUE(parsed.error.has_value());
  const Error& error = *parsed.error;
  EXPECT_EQ(error.code, c.code) << error.message;
  EXPECT_EQ(error.path, c.path) << error.message;
  EXPECT_FALSE(error.message.empty());
  // The message names the field it is about.
  if (!error.path.empty()) {
    EXPECT_NE(error.message.find(error.path), std::string::npos) << error.message;
  }

  const json doc = ErrorDocument(error);
  EXPECT_EQ(doc.at("error").at("code"), c.code);
  EXPECT_EQ(doc.at("error").contains("path"), !error.path.empty());
  EXPECT_NO_THROW(doc.dump());
}

INSTANTIATE_TEST_SUITE_P(Table, InvalidTaskTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<InvalidCase>& info) {
                           return std::string(info.param.name);
                         });

TEST(InvalidTaskTableTest, HasAtLeastThirtyCases) { EXPECT_GE(Cases().size(), 30u); }

TEST(InvalidTaskMessageTest, TypoSuggestsTheField) {
  json task = ContractTask();
  Link(task, 0)["lenght"] = 0.1;
  Link(task, 0).erase("length");
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_NE(parsed.error->message.find("did you mean \"length\""), std::string::npos)
      << parsed.error->message;
}

TEST(InvalidTaskMessageTest, ParseErrorGivesTheByteOffset) {
  const ParsedTask parsed = ParseTask("{\"robot\": tru}");
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->code, "parse_error");
  EXPECT_NE(parsed.error->message.find("at byte "), std::string::npos) << parsed.error->message;
}

TEST(InvalidTaskMessageTest, AControlCharacterInTheNameIsPlaced) {
  json task = ContractTask();
  task["name"] = "lab\nrun";
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_NE(parsed.error->message.find("got one at byte 3"), std::string::npos)
      << parsed.error->message;
}

TEST(InvalidTaskMessageTest, SaysWhatWasExpectedAndWhatCame) {
  json task = ContractTask();
  Link(task, 1)["mass"] = -0.25;
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_NE(parsed.error->message.find(">= 0"), std::string::npos) << parsed.error->message;
  EXPECT_NE(parsed.error->message.find("-0.25"), std::string::npos) << parsed.error->message;
}

TEST(InvalidTaskMessageTest, ContradictoryWaypointsNameBoth) {
  json task = OptimizeTask();
  Waypoint(task, 1)["time"] = 0.0;
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  const std::string& message = parsed.error->message;
  EXPECT_NE(message.find("contradictory waypoints"), std::string::npos) << message;
  EXPECT_NE(message.find("waypoints 1 and 2"), std::string::npos) << message;  // from 1
  EXPECT_NE(message.find("[1.4, -1.7]"), std::string::npos) << message;
}

// Waypoints at one time agree to core's kSameWaypointPosition (FindWaypointConflict, which
// ResolveWaypoints applies too): a second q(0) off by twice it is refused at parse, one off by
// half of it is the same waypoint; a q whose tip is at a point on the other elbow branch is
// refused, on the point's own branch it is accepted.
TEST(InvalidTaskMessageTest, WaypointsAtOneTimeAgreeToTheCoresTolerance) {
  auto with_second_at_zero = [](const json& waypoint) {
    json task = OptimizeTask();
    task["trajectory"]["optimize"]["waypoints"].push_back(waypoint);
    return ParseTask(task.dump());
  };
  auto joints = [](double q2) { return json{{"time", 0}, {"q", {1.4, q2}}, {"rest", true}}; };
  const ParsedTask past = with_second_at_zero(joints(-1.7 + 2.0 * kSameWaypointPosition));
  ASSERT_TRUE(past.error);
  EXPECT_EQ(past.error->path, "/trajectory/optimize/waypoints/2/time");
  EXPECT_NE(past.error->message.find("waypoints 1 and 3"), std::string::npos)
      << past.error->message;
  const ParsedTask within = with_second_at_zero(joints(-1.7 + 0.5 * kSameWaypointPosition));
  EXPECT_FALSE(within.error) << within.error->message;

  // The tip of the contract's 0.1 m links at q = (1.4, −1.7): x > 0, q2 < 0, elbow "up".
  const double x = 0.1 * std::cos(1.4) + 0.1 * std::cos(1.4 - 1.7);
  const double y = 0.1 * std::sin(1.4) + 0.1 * std::sin(1.4 - 1.7);
  auto point = [&](const char* elbow) {
    return json{{"time", 0}, {"point", {x, y}}, {"elbow", elbow}, {"rest", true}};
  };
  const ParsedTask other = with_second_at_zero(point("down"));
  ASSERT_TRUE(other.error);
  EXPECT_NE(other.error->message.find("other elbow branch"), std::string::npos)
      << other.error->message;
  const ParsedTask same = with_second_at_zero(point("up"));
  EXPECT_FALSE(same.error) << same.error->message;
}

TEST(InvalidTaskMessageTest, PointOnOneLinkSaysGiveQ) {
  json task = OneLinkTask();
  Waypoint(task, 1).erase("q");
  Waypoint(task, 1)["point"] = {0.0, 0.1};
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->path, "/trajectory/optimize/waypoints/1/point");
  EXPECT_NE(parsed.error->message.find("\"q\""), std::string::npos) << parsed.error->message;
}

TEST(InvalidTaskMessageTest, ElbowOnThreeLinksExplains) {
  json task = ThreeLinkTask();
  Waypoint(task, 1)["elbow"] = "up";
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_NE(parsed.error->message.find("two-link arms only"), std::string::npos)
      << parsed.error->message;
  EXPECT_NE(parsed.error->message.find("3 links"), std::string::npos) << parsed.error->message;
}

TEST(InvalidTaskMessageTest, TooFewSamplesForHarmonicExplains) {
  json task = SamplesTask(8);
  Samples(task)["max_harmonic"] = 5;
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_NE(parsed.error->message.find("too few samples"), std::string::npos)
      << parsed.error->message;
  EXPECT_NE(parsed.error->message.find("11 samples"), std::string::npos) << parsed.error->message;
}

// Documents built in memory (the daemon's path) can hold what JSON text cannot.
TEST(InvalidTaskJsonTest, NotANumberInMemoryIsInvalid) {
  json task = ContractTask();
  Link(task, 0)["com"] = std::nan("");
  const ParsedTask parsed = ParseTaskJson(task);
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->code, "invalid_value");
  EXPECT_EQ(parsed.error->path, "/robot/links/0/com");
}

TEST(InvalidTaskJsonTest, InfinityInMemoryIsInvalid) {
  json task = ContractTask();
  Joint(task, 0)["stiffness"]["max"] = std::numeric_limits<double>::infinity();
  const ParsedTask parsed = ParseTaskJson(task);
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->code, "invalid_value");
  EXPECT_EQ(parsed.error->path, "/actuator/joints/0/stiffness/max");
}

}  // namespace
}  // namespace springtune::proto
