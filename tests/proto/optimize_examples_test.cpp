// Every `optimize` task of examples/, solved as `springtune solve` and the daemon's workers
// solve it (proto::SolveTask): it ends solved (acceptable only with a note saying why), never
// at an iteration or time limit; its objective matches the checked-in figure to 1e-6
// relative; `objective_by_harmonics` tells the truth about `history`; a JT optimum is no worse
// than its best sinusoid. Correctness only: bench_optimize measures the time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

namespace springtune::proto {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// solver.objective of each example on this build (Debian 12, x86-64), from `springtune solve`.
// A change of the optimiser that moves one is a change of its result: say why in the commit.
const std::map<std::string, double>& ExpectedObjectives() {
  static const std::map<std::string, double> expected = {
      {"jt_high_gear_optimize.json", 0.040330923101224075},
      {"jt_pick_and_place_optimize.json", 1.6467268516217428},
      {"pea_vertical_optimize.json", 3.9343874673981843e-05},
      {"table3_sea_j2_optimize.json", 0.00011538748799926422},
      {"table3_torque_limited_optimize.json", 0.00011579503044619641},
      {"three_link_optimize.json", 5.9611441869888662},
      {"urdf_three_dof_optimize.json", 1.3541152148437465},
      // Two minima lie within 0.5 % of each other at this task's 3 harmonics (422.285 and
      // 424.149); which one Newton reaches from the sinusoid turns on the last bits of the
      // load. The vectorised sin and cos of the load sweep (lanes.hpp) moved it to the second.
      {"urdf_ur5_optimize.json", 424.14863030446895},
  };
  return expected;
}

std::vector<std::string> OptimizeExamples() {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".json" && name.find("optimize") != std::string::npos) {
      names.push_back(name);
    }
  }
  std::sort(names.begin(), names.end());
  return names;
}

json Solve(const std::string& name) {
  const fs::path path = fs::path(SPRINGTUNE_SOURCE_DIR) / "examples" / name;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string document = text.str();
  if (auto bad = InlineUrdfFile(&document, path.parent_path().string())) {
    ADD_FAILURE() << name << ": " << bad->message;
    return json();
  }
  ParsedTask parsed = ParseTask(document);
  if (!parsed.ok()) {
    ADD_FAILURE() << name << ": " << parsed.error->message;
    return json();
  }
  const SolveOutcome out = SolveTask(*parsed.task);
  if (!out.result) {
    ADD_FAILURE() << name << ": " << out.error->message;
    return json();
  }
  return *out.result;
}

class OptimizeExampleTest : public ::testing::TestWithParam<std::string> {};

TEST_P(OptimizeExampleTest, EndsSolvedAtItsCheckedInObjective) {
  const std::string name = GetParam();
  const json result = Solve(name);
  ASSERT_TRUE(result.is_object());
  const json& solver = result.at("solver");
  const std::string status = solver.at("status").get<std::string>();
  EXPECT_TRUE(status == "solved" || status == "acceptable") << name << ": " << status;
  if (status == "acceptable") {
    EXPECT_FALSE(solver.at("notes").empty()) << name << ": acceptable without a note";
  }
  const double objective = solver.at("objective").get<double>();
  const auto expected = ExpectedObjectives().find(name);
  ASSERT_NE(expected, ExpectedObjectives().end())
      << name << " has no checked-in objective; its objective is " << std::setprecision(17)
      << objective;
  EXPECT_NEAR(objective, expected->second, 1e-6 * std::fabs(expected->second))
      << name << std::setprecision(17) << ": objective " << objective;

  // objective_by_harmonics: entry h − 1 is the best met with at most h harmonics, so it never
  // rises, its entry at the returned count is the objective, and no feasible point of the
  // history with at most h harmonics is better (the JT history is of the smoothed index, which
  // lies above the exact one).
  const json& by_h = solver.at("objective_by_harmonics");
  const int harmonics = solver.at("harmonics").get<int>();
  ASSERT_GE(static_cast<int>(by_h.size()), harmonics);
  EXPECT_NEAR(by_h[harmonics - 1].get<double>(), objective, 1e-12 * std::fabs(objective));
  double previous = INFINITY;
  for (std::size_t h = 0; h < by_h.size(); ++h) {
    if (by_h[h].is_null()) {
      EXPECT_TRUE(std::isinf(previous)) << name << ": a null after a value at " << h + 1;
      continue;
    }
    EXPECT_LE(by_h[h].get<double>(), previous) << name << " at " << h + 1 << " harmonics";
    previous = by_h[h].get<double>();
  }
  // The returned objective is on the converged grid: no feasible iterate of that grid (the
  // polish's) with at most its harmonics is better. Iterates of the search grid differ in the
  // last digits and are not compared; Ipopt's iterates count as feasible to 1e-9.
  const json& history = solver.at("history");
  const bool jt = result.at("index") == "JT";
  const std::size_t entries = history.at("objective").size();
  ASSERT_EQ(history.at("samples").size(), entries);
  int final_grid = 0;
  for (const json& s : history.at("samples")) final_grid = std::max(final_grid, s.get<int>());
  int compared = 0;
  for (std::size_t i = 0; i < entries && !jt; ++i) {
    if (history["samples"][i] != final_grid || history["objective"][i].is_null() ||
        history["infeasibility"][i] > 1e-9 || history["harmonics"][i].get<int>() > harmonics) {
      continue;
    }
    ++compared;
    EXPECT_LE(objective, history["objective"][i].get<double>() * (1.0 + 1e-12))
        << name << ": history entry " << i << " is better";
  }
  if (!jt) {
    EXPECT_GT(compared, 0) << name << ": no iterate on the converged grid";
  }
  // JT: the exact index of the optimum against that of the best sinusoid.
  if (jt) {
    bool compared = false;
    for (const json& entry : result.at("comparison")) {
      if (entry.at("label") != "sinusoid") continue;
      compared = true;
      EXPECT_LE(result.at("indices").at("JT").get<double>(),
                entry.at("indices").at("JT").get<double>())
          << name;
    }
    EXPECT_TRUE(compared) << name << " has no sinusoid to compare with";
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, OptimizeExampleTest, ::testing::ValuesIn(OptimizeExamples()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string n = info.param.substr(0, info.param.rfind('.'));
                           for (char& c : n) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return n;
                         });

}  // namespace
}  // namespace springtune::proto
