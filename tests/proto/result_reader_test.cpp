// The result reader (result_reader.hpp) against the writer (result.hpp): every result the
// writer makes of the examples (a SEA, a PEA, an optimize task, a rigid joint's null stiffness)
// reads back to the members of its own text, and each member the reader holds, missing or of
// the wrong type, is an error at its JSON pointer. A member renamed in the writer fails the
// round trip; one renamed in a stored document fails the table.
#include "springtune/proto/result_reader.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

json SolvedExample(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  const ParsedTask parsed = ParseTask(text.str());
  EXPECT_TRUE(parsed.ok()) << name << ": " << parsed.error->message;
  if (!parsed.ok()) return json();
  const SolveOutcome solved = SolveTask(*parsed.task);
  EXPECT_TRUE(solved.result.has_value()) << name;
  return solved.result ? *solved.result : json();
}

json NumberOrNull(const std::optional<double>& x) { return x ? json(*x) : json(nullptr); }

json PerJoint(const std::vector<std::optional<double>>& v) {
  json out = json::array();
  for (const auto& x : v) out.push_back(NumberOrNull(x));
  return out;
}

// The view equals the document's own members, compared as JSON text reads them.
void ExpectReadsBack(const json& doc, const std::string& name) {
  const ParsedResult read = ReadResult(doc);
  ASSERT_TRUE(read.ok()) << name << ": " << read.error->message;
  const ResultView& r = *read.result;
  EXPECT_EQ(ToString(r.actuator), doc["actuator"].get<std::string>()) << name;
  EXPECT_EQ(json(r.joint_names), doc["joint_names"]) << name;
  EXPECT_EQ(r.joints(), static_cast<int>(doc["trajectory"]["q"].size())) << name;
  EXPECT_EQ(r.trajectory.period, doc["trajectory"]["period"].get<double>()) << name;
  EXPECT_EQ(json(r.trajectory.theta), doc["trajectory"]["theta"]) << name;
  EXPECT_EQ(json(r.trajectory.q), doc["trajectory"]["q"]) << name;
  EXPECT_EQ(json(r.trajectory.tau), doc["trajectory"]["tau"]) << name;
  EXPECT_EQ(r.trajectory.samples(), doc["trajectory"]["q"][0].size()) << name;
  EXPECT_EQ(PerJoint(r.stiffness), doc["stiffness"]) << name;
  if (doc["preload"].is_null()) {
    EXPECT_TRUE(r.preload.empty()) << name;
  } else {
    EXPECT_EQ(PerJoint(r.preload), doc["preload"]) << name;
  }
  EXPECT_EQ(IndicesJson(r.indices), doc["indices"]) << name;
  EXPECT_EQ(NumberOrNull(r.savings_vs_rigid), doc["savings_vs_rigid"]) << name;
  ASSERT_EQ(r.comparison.size(), doc["comparison"].size()) << name;
  for (std::size_t i = 0; i < r.comparison.size(); ++i) {
    const json& entry = doc["comparison"][i];
    EXPECT_EQ(r.comparison[i].label, entry["label"].get<std::string>()) << name;
    EXPECT_EQ(PerJoint(r.comparison[i].stiffness), entry["stiffness"]) << name;
    if (entry.contains("preload")) {
      EXPECT_EQ(PerJoint(r.comparison[i].preload), entry["preload"]) << name;
    } else {
      EXPECT_TRUE(r.comparison[i].preload.empty()) << name;
    }
  }
  EXPECT_EQ(r.integration_samples, doc["integration"]["samples"].get<int>()) << name;
  ASSERT_EQ(r.fourier.has_value(), doc.contains("fourier")) << name;
  if (r.fourier) {
    const json& f = doc["fourier"];
    EXPECT_EQ(r.fourier->period, f["period"].get<double>()) << name;
    ASSERT_EQ(r.fourier->dof(), static_cast<int>(f["joints"].size())) << name;
    for (int j = 0; j < r.fourier->dof(); ++j) {
      const json& joint = f["joints"][static_cast<std::size_t>(j)];
      EXPECT_EQ(r.fourier->offset(j), joint["offset"].get<double>()) << name;
      ASSERT_EQ(r.fourier->harmonics(), static_cast<int>(joint["cos"].size())) << name;
      for (int k = 0; k < r.fourier->harmonics(); ++k) {
        EXPECT_EQ(r.fourier->cos_coeff(j, k), joint["cos"][static_cast<std::size_t>(k)]) << name;
        EXPECT_EQ(r.fourier->sin_coeff(j, k), joint["sin"][static_cast<std::size_t>(k)]) << name;
      }
    }
  }
}

TEST(ResultReaderTest, ReadsBackWhatTheWriterMakesOfTheExamples) {
  int kinds = 0;
  for (const char* name : {"table2_sea_j1.json", "pea_vertical.json", "samples_measured.json",
                           "table3_sea_j2_optimize.json"}) {
    const json doc = SolvedExample(name);
    ExpectReadsBack(doc, name);
    ++kinds;
  }
  EXPECT_EQ(kinds, 4);
}

// An optimize task's `fourier`, each member of it missing or mistyped.
TEST(ResultReaderTest, AnOptimizeResultsFourierNamesItsMembers) {
  const json doc = SolvedExample("table3_sea_j2_optimize.json");
  ASSERT_TRUE(doc.contains("fourier"));
  const std::vector<std::pair<std::function<void(json&)>, const char*>> cases = {
      {[](json& f) { f["period"] = -1.0; }, "/fourier/period"},
      {[](json& f) { f.erase("joints"); }, "/fourier/joints"},
      {[](json& f) { f["joints"].erase(0); }, "/fourier/joints"},
      {[](json& f) { f["joints"][1].erase("offset"); }, "/fourier/joints/1/offset"},
      {[](json& f) { f["joints"][1].erase("sin"); }, "/fourier/joints/1/sin"},
      {[](json& f) { f["joints"][1]["cos"].erase(0); }, "/fourier/joints/1/cos"},
      {[](json& f) { f["joints"][0]["sin"][0] = "x"; }, "/fourier/joints/0/sin/0"},
  };
  for (const auto& [edit, path] : cases) {
    json d = doc;
    edit(d["fourier"]);
    const ParsedResult read = ReadResult(d);
    ASSERT_FALSE(read.ok()) << path;
    EXPECT_EQ(read.error->path, path) << read.error->message;
    EXPECT_EQ(read.error->message.rfind(path, 0), 0u) << read.error->message;
  }
}

TEST(ResultReaderTest, APeaHasItsPreloadsAndASeaNone) {
  const ParsedResult pea = ReadResult(SolvedExample("pea_vertical.json"));
  ASSERT_TRUE(pea.ok()) << pea.error->message;
  EXPECT_EQ(pea.result->actuator, ActuatorType::kPea);
  EXPECT_EQ(pea.result->preload.size(), static_cast<std::size_t>(pea.result->joints()));
  const ParsedResult sea = ReadResult(SolvedExample("table2_sea_j1.json"));
  ASSERT_TRUE(sea.ok()) << sea.error->message;
  EXPECT_EQ(sea.result->actuator, ActuatorType::kSea);
  EXPECT_TRUE(sea.result->preload.empty());
}

TEST(ResultReaderTest, ARigidJointsNullStiffnessReadsAsNone) {
  json doc = SolvedExample("table2_sea_j1.json");
  doc["stiffness"][1] = nullptr;  // as the writer writes K = +inf
  doc["savings_vs_rigid"] = nullptr;
  doc["indices"]["JT"] = nullptr;
  ExpectReadsBack(doc, "rigid joint 1");
  const ParsedResult read = ReadResult(doc);
  ASSERT_TRUE(read.ok());
  EXPECT_TRUE(read.result->stiffness[0].has_value());
  EXPECT_FALSE(read.result->stiffness[1].has_value());
  EXPECT_FALSE(read.result->savings_vs_rigid.has_value());
  EXPECT_FALSE(read.result->indices.JT.has_value());
}

struct ResultErrorCase {
  const char* name;
  std::function<void(json&)> edit;
  const char* code;
  const char* path;
};

void PrintTo(const ResultErrorCase& c, std::ostream* os) { *os << c.name; }

const json& Table2Result() {
  static const json doc = SolvedExample("table2_sea_j1.json");
  return doc;
}

class ResultReaderErrorTest : public ::testing::TestWithParam<ResultErrorCase> {};

TEST_P(ResultReaderErrorTest, NamesTheMember) {
  const ResultErrorCase& c = GetParam();
  json doc = Table2Result();
  c.edit(doc);
  const ParsedResult read = ReadResult(doc);
  ASSERT_FALSE(read.ok()) << "read although " << c.name;
  EXPECT_EQ(read.error->code, c.code) << read.error->message;
  EXPECT_EQ(read.error->path, c.path) << read.error->message;
  EXPECT_EQ(read.error->message.rfind(read.error->path, 0), 0u) << read.error->message;
}

// Each member the reader holds, missing and of the wrong type.
std::vector<ResultErrorCase> Cases() {
  const auto erase = [](const char* key) { return [key](json& d) { d.erase(key); }; };
  const auto erase_in = [](const char* block, const char* key) {
    return [block, key](json& d) { d[block].erase(key); };
  };
  const auto set = [](const char* key, json v) { return [key, v](json& d) { d[key] = v; }; };
  const auto set_in = [](const char* block, const char* key, json v) {
    return [block, key, v](json& d) { d[block][key] = v; };
  };
  return {
      {"NotAnObject", [](json& d) { d = json::array(); }, "missing_field", "/trajectory"},
      {"NoTrajectory", erase("trajectory"), "missing_field", "/trajectory"},
      {"NoJointNames", erase("joint_names"), "missing_field", "/joint_names"},
      {"JointNamesNotArray", set("joint_names", "a"), "type_error", "/joint_names"},
      {"JointNameNotString", [](json& d) { d["joint_names"][1] = 2; }, "type_error",
       "/joint_names/1"},
      {"TrajectoryNotObject", set("trajectory", 1), "type_error", "/trajectory"},
      {"NoPeriod", erase_in("trajectory", "period"), "missing_field", "/trajectory/period"},
      {"PeriodText", set_in("trajectory", "period", "1 s"), "type_error", "/trajectory/period"},
      {"PeriodZero", set_in("trajectory", "period", 0.0), "invalid_value", "/trajectory/period"},
      {"NoTheta", erase_in("trajectory", "theta"), "missing_field", "/trajectory/theta"},
      {"ThetaNotArray", set_in("trajectory", "theta", json::object()), "type_error",
       "/trajectory/theta"},
      {"NoQ", erase_in("trajectory", "q"), "missing_field", "/trajectory/q"},
      {"QOneJoint", [](json& d) { d["trajectory"]["q"].erase(1); }, "mismatch", "/trajectory/q"},
      {"QRowShort", [](json& d) { d["trajectory"]["q"][1].erase(0); }, "mismatch",
       "/trajectory/q/1"},
      {"NoTau", erase_in("trajectory", "tau"), "missing_field", "/trajectory/tau"},
      {"TauSampleNull", [](json& d) { d["trajectory"]["tau"][1][7] = nullptr; }, "type_error",
       "/trajectory/tau/1/7"},
      {"NoActuator", erase("actuator"), "missing_field", "/actuator"},
      {"ActuatorRigid", set("actuator", "rigid"), "invalid_value", "/actuator"},
      {"NoStiffness", erase("stiffness"), "missing_field", "/stiffness"},
      {"StiffnessNotArray", set("stiffness", 0.5), "type_error", "/stiffness"},
      {"StiffnessText", [](json& d) { d["stiffness"][1] = "stiff"; }, "type_error", "/stiffness/1"},
      {"StiffnessCount", [](json& d) { d["stiffness"].erase(0); }, "mismatch", "/stiffness"},
      {"NoPreload", erase("preload"), "missing_field", "/preload"},
      {"PreloadText", set("preload", "none"), "type_error", "/preload"},
      {"PreloadCount", set("preload", json::array({0.1})), "mismatch", "/preload"},
      {"NoIndices", erase("indices"), "missing_field", "/indices"},
      {"IndicesNotObject", set("indices", json::array()), "type_error", "/indices"},
      {"NoJ2", erase_in("indices", "J2"), "missing_field", "/indices/J2"},
      {"JTText", set_in("indices", "JT", "many"), "type_error", "/indices/JT"},
      {"NoSavings", erase("savings_vs_rigid"), "missing_field", "/savings_vs_rigid"},
      {"SavingsText", set("savings_vs_rigid", "62 %"), "type_error", "/savings_vs_rigid"},
      {"NoComparison", erase("comparison"), "missing_field", "/comparison"},
      {"ComparisonNotArray", set("comparison", json::object()), "type_error", "/comparison"},
      {"ComparisonNoLabel", [](json& d) { d["comparison"][1].erase("label"); }, "missing_field",
       "/comparison/1/label"},
      {"ComparisonLabelNumber", [](json& d) { d["comparison"][1]["label"] = 1; }, "type_error",
       "/comparison/1/label"},
      {"ComparisonNoStiffness", [](json& d) { d["comparison"][0].erase("stiffness"); },
       "missing_field", "/comparison/0/stiffness"},
      {"ComparisonStiffnessText", [](json& d) { d["comparison"][0]["stiffness"][1] = "x"; },
       "type_error", "/comparison/0/stiffness/1"},
      {"ComparisonPreloadCount", [](json& d) { d["comparison"][0]["preload"] = {0.1}; }, "mismatch",
       "/comparison/0/preload"},
      {"NoIntegration", erase("integration"), "missing_field", "/integration"},
      {"NoIntegrationSamples", erase_in("integration", "samples"), "missing_field",
       "/integration/samples"},
      {"IntegrationSamplesHalf", set_in("integration", "samples", 2.5), "type_error",
       "/integration/samples"},
      {"IntegrationSamplesZero", set_in("integration", "samples", 0), "invalid_value",
       "/integration/samples"},
      {"FourierNotObject", set("fourier", 3), "type_error", "/fourier"},
      {"FourierNoPeriod", set("fourier", json::object({{"joints", json::array()}})),
       "missing_field", "/fourier/period"},
      // A renamed member is a missing one, wherever the reader looks.
      {"StiffnessRenamed",
       [](json& d) {
         d["springs"] = d["stiffness"];
         d.erase("stiffness");
       },
       "missing_field", "/stiffness"},
  };
}

INSTANTIATE_TEST_SUITE_P(Table, ResultReaderErrorTest, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<ResultErrorCase>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace springtune::proto
