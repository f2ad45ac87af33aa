// The real springtune binary: every example solves with exit 0 and a result carrying the
// contract's fields (optimize examples also their sinusoid, solver and fourier blocks, with the
// waypoints met); invalid and infeasible tasks exit 2 with the error document on stderr; stdin
// and --progress work.
// Runs the program through /bin/sh (popen) with stderr redirected to a temporary file, so that
// stdout and stderr are read separately.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string Quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A file in the temporary directory, removed at the end of the test.
class TempFile {
 public:
  explicit TempFile(const std::string& content = "") {
    char name[] = "/tmp/springtune_cli_test_XXXXXX";
    const int fd = mkstemp(name);
    EXPECT_GE(fd, 0);
    close(fd);
    path_ = name;
    std::ofstream(path_, std::ios::binary) << content;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// `args` are appended to the binary's path as they are (the caller quotes).
Outcome Springtune(const std::string& args, const std::string& stdin_file = "") {
  TempFile err;
  std::string command = Quote(SPRINGTUNE_CLI) + " " + args + " 2>" + Quote(err.path());
  if (!stdin_file.empty()) command += " <" + Quote(stdin_file);
  Outcome run;
  FILE* pipe = popen(command.c_str(), "r");
  EXPECT_NE(pipe, nullptr);
  if (pipe == nullptr) return run;
  char buffer[1 << 16];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof buffer, pipe)) > 0) run.out.append(buffer, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  run.err = ReadFile(err.path());
  return run;
}

std::vector<std::string> Examples() {
  std::vector<std::string> files;
  for (const auto& entry :
       fs::directory_iterator(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

json ParseOrFail(const std::string& text) {
  json doc = json::parse(text, nullptr, false);
  EXPECT_FALSE(doc.is_discarded()) << "not JSON: " << text.substr(0, 400);
  return doc;
}

void ExpectIndices(const json& indices, bool jt) {
  ASSERT_TRUE(indices.is_object()) << indices;
  EXPECT_TRUE(indices["J1"].is_number()) << indices;
  EXPECT_TRUE(indices["J2"].is_number()) << indices;
  if (jt) {
    EXPECT_TRUE(indices["JT"].is_number()) << indices;
  }
  EXPECT_TRUE(indices.contains("JT")) << indices;
}

void ExpectJointMajor(const json& m, std::size_t joints, std::size_t samples, const char* key) {
  ASSERT_TRUE(m.is_array()) << key;
  ASSERT_EQ(m.size(), joints) << key;
  for (const json& row : m) {
    ASSERT_EQ(row.size(), samples) << key;
    for (const json& v : row) EXPECT_TRUE(v.is_number()) << key;
  }
}

double Relative(double a, double b) { return std::fabs(a - b) / std::max(std::fabs(b), 1e-300); }

// The sampled trajectory meets every waypoint that falls on a sample: position (joint or
// Cartesian, by the forward kinematics of the task's links) and, at rest, zero velocity.
void ExpectWaypointsMet(const json& task, const json& result) {
  const json& optimize = task["trajectory"]["optimize"];
  const double period = optimize["period"].get<double>();
  const json& traj = result["trajectory"];
  const std::size_t n = traj["t"].size();
  const std::size_t dof = result["stiffness"].size();
  for (std::size_t i = 0; i < optimize["waypoints"].size(); ++i) {
    const json& w = optimize["waypoints"][i];
    const double at = w["time"].get<double>() / period * static_cast<double>(n);
    const auto k = static_cast<std::size_t>(std::llround(at));
    if (std::fabs(at - static_cast<double>(k)) > 1e-9 || k >= n) continue;
    SCOPED_TRACE("waypoint " + std::to_string(i));
    if (w.contains("q")) {
      for (std::size_t j = 0; j < dof; ++j) {
        EXPECT_NEAR(traj["q"][j][k].get<double>(), w["q"][j].get<double>(), 1e-6) << j;
      }
    } else if (task["robot"].contains("links")) {
      // A planar arm's end effector (physics.md §1); a URDF robot's tip is held to its point by
      // the core's optimiser tests (TipPosition).
      double x = 0.0, y = 0.0, angle = 0.0;
      for (std::size_t j = 0; j < dof; ++j) {
        angle += traj["q"][j][k].get<double>();
        const double length = task["robot"]["links"][j]["length"].get<double>();
        x += length * std::cos(angle);
        y += length * std::sin(angle);
      }
      EXPECT_NEAR(x, w["point"][0].get<double>(), 1e-6);
      EXPECT_NEAR(y, w["point"][1].get<double>(), 1e-6);
    }
    if (w.value("rest", false)) {
      for (std::size_t j = 0; j < dof; ++j) {
        EXPECT_NEAR(traj["qd"][j][k].get<double>(), 0.0, 1e-6) << j;
      }
    }
  }
}

// What an optimize task's result adds to the stiffness document.
void ExpectOptimizeParts(const json& task, const json& result) {
  const std::size_t dof = result["stiffness"].size();
  const std::string index = task["index"].get<std::string>();
  const json& solver = result["solver"];
  const std::string status = solver["status"].get<std::string>();
  EXPECT_TRUE(status == "solved" || status == "acceptable") << status << ": " << solver["message"];
  EXPECT_GT(solver["iterations"].get<int>(), 0);
  EXPECT_GE(solver["harmonics"].get<int>(), 1);
  EXPECT_LE(solver["constraint_violation"].get<double>(), 1e-6);
  EXPECT_TRUE(solver["objective_by_harmonics"].is_array());
  // Every Ipopt iteration, for the dashboard's plot of the solve after the fact.
  const json& history = solver["history"];
  ASSERT_EQ(history["iteration"].size(), history["objective"].size());
  EXPECT_EQ(history["iteration"].size(), history["harmonics"].size());
  EXPECT_GE(history["iteration"].size(), solver["iterations"].get<std::size_t>());
  EXPECT_TRUE(solver["message"].is_string());
  EXPECT_TRUE(solver["notes"].is_array());
  // The optimiser's objective is the index of the whole arm at the optimal springs, on the
  // optimiser's own grid (JT, with its unrecovered braking power, converges slowest in it).
  EXPECT_LT(Relative(solver["objective"].get<double>(), result["indices"][index].get<double>()),
            index == "JT" ? 2e-2 : 1e-3)
      << solver["objective"] << " vs " << result["indices"][index];

  const json* optimal = nullptr;
  const json* sinusoid = nullptr;
  for (const json& entry : result["comparison"]) {
    if (entry["label"] == "optimal") optimal = &entry;
    if (entry["label"] == "sinusoid") sinusoid = &entry;
  }
  ASSERT_NE(optimal, nullptr);
  if (result["sinusoid"].is_null()) {
    // No sinusoid meets the task's constraints (the torque-limited example): the entry is
    // left out and the solver's notes say why.
    EXPECT_EQ(sinusoid, nullptr);
    ASSERT_FALSE(solver["notes"].empty());
  } else {
    ASSERT_NE(sinusoid, nullptr) << solver["notes"];
    EXPECT_EQ((*sinusoid)["stiffness"].size(), dof);
    // The optimised trajectory is never worse than the best sinusoid, each with its own springs.
    const double j_optimal = (*optimal)["indices"][index].get<double>();
    const double j_sinusoid = (*sinusoid)["indices"][index].get<double>();
    EXPECT_GE(j_sinusoid, j_optimal * (1.0 - 1e-6)) << index;
    EXPECT_TRUE(result["savings_vs_sinusoid"].is_number());
    EXPECT_TRUE(result["sinusoid"]["fourier"].is_object());
  }

  const json& fourier = result["fourier"];
  EXPECT_DOUBLE_EQ(fourier["period"].get<double>(),
                   task["trajectory"]["optimize"]["period"].get<double>());
  ASSERT_EQ(fourier["joints"].size(), dof);
  for (const json& joint : fourier["joints"]) {
    EXPECT_TRUE(joint["offset"].is_number());
    EXPECT_EQ(joint["cos"].size(), static_cast<std::size_t>(solver["harmonics"].get<int>()));
    EXPECT_EQ(joint["sin"].size(), joint["cos"].size());
  }
  ExpectWaypointsMet(task, result);
}

class ExampleTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleTest, SolvesWithTheContractFields) {
  const std::string file = GetParam();
  const json task = ParseOrFail(ReadFile(file));
  const std::size_t dof = task["actuator"]["joints"].size();
  const bool pea = task["actuator"]["type"] == "pea";
  bool motors = true;
  for (const json& joint : task["actuator"]["joints"]) motors = motors && joint.contains("motor");
  const std::size_t samples = task.contains("output") && task["output"].contains("samples")
                                  ? task["output"]["samples"].get<std::size_t>()
                                  : 256;

  const Outcome run = Springtune("solve " + Quote(file));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_TRUE(run.err.empty()) << run.err;
  const json result = ParseOrFail(run.out);

  ASSERT_TRUE(result["stiffness"].is_array());
  EXPECT_EQ(result["stiffness"].size(), dof);
  ASSERT_TRUE(result["joint_names"].is_array());
  EXPECT_EQ(result["joint_names"].size(), dof);
  EXPECT_TRUE(result["warnings"].is_array());
  if (pea) {
    ASSERT_TRUE(result["preload"].is_array());
    EXPECT_EQ(result["preload"].size(), dof);
  } else {
    EXPECT_TRUE(result.contains("preload") && result["preload"].is_null());
  }
  ExpectIndices(result["indices"], motors);
  EXPECT_TRUE(result["savings_vs_rigid"].is_number());
  EXPECT_GE(result["savings_vs_rigid"].get<double>(), -1e-9);  // never worse than rigid

  std::set<std::string> labels;
  for (const json& entry : result["comparison"]) {
    labels.insert(entry["label"].get<std::string>());
    ExpectIndices(entry["indices"], motors);
    EXPECT_EQ(entry["stiffness"].size(), dof);
    EXPECT_EQ(entry["per_joint"].size(), dof);
  }
  for (const char* label : {"optimal", "rigid", "stiffness_min", "stiffness_max"}) {
    EXPECT_EQ(labels.count(label), 1u) << label;
  }

  const json& traj = result["trajectory"];
  EXPECT_DOUBLE_EQ(traj["period"].get<double>(),
                   task["trajectory"].begin().value()["period"].get<double>());
  ASSERT_EQ(traj["t"].size(), samples);
  for (const char* key : {"q", "qd", "qdd", "theta", "tau", "omega"}) {
    ExpectJointMajor(traj[key], dof, samples, key);
  }
  if (task["trajectory"].contains("optimize")) {
    ExpectOptimizeParts(task, result);
  } else {
    EXPECT_EQ(result["solver"]["status"], "solved");
    EXPECT_FALSE(result.contains("fourier"));
  }
  EXPECT_TRUE(result["solver"]["time_ms"].is_number());
  EXPECT_EQ(result["index"], task["index"]);
  EXPECT_EQ(result["per_joint"].size(), dof);
  EXPECT_EQ(result["stiffness_sweep"].size(), dof);
  EXPECT_TRUE(result["integration"]["samples"].is_number_integer());
}

INSTANTIATE_TEST_SUITE_P(Examples, ExampleTest, ::testing::ValuesIn(Examples()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = fs::path(info.param).stem().string();
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

std::string ContractExample() {
  return ReadFile(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j2.json");
}

TEST(CliSolveTest, ThereAreExamples) { EXPECT_GE(Examples().size(), 5u); }

TEST(CliSolveTest, InvalidTaskExitsTwoWithTheErrorDocument) {
  json task = ParseOrFail(ContractExample());
  task["robot"]["links"][1]["mass"] = -0.2;
  const TempFile file(task.dump());
  const Outcome run = Springtune("solve " + Quote(file.path()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(run.out.empty()) << run.out;
  const json error = ParseOrFail(run.err);
  EXPECT_EQ(error["error"]["code"], "invalid_value");
  EXPECT_EQ(error["error"]["path"], "/robot/links/1/mass");
  EXPECT_TRUE(error["error"]["message"].is_string());
}

TEST(CliSolveTest, StdinIsReadWithDash) {
  const std::string file = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j2.json";
  const Outcome from_stdin = Springtune("solve -", file);
  ASSERT_EQ(from_stdin.exit_code, 0) << from_stdin.err;
  const Outcome from_file = Springtune("solve " + Quote(file));
  ASSERT_EQ(from_file.exit_code, 0) << from_file.err;
  EXPECT_EQ(ParseOrFail(from_stdin.out)["stiffness"], ParseOrFail(from_file.out)["stiffness"]);
}

TEST(CliSolveTest, MalformedStdinIsAParseError) {
  const TempFile file("{\"robot\": ");
  const Outcome run = Springtune("solve -", file.path());
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(ParseOrFail(run.err)["error"]["code"], "parse_error");
}

TEST(CliSolveTest, UnreadableFileIsAnIoError) {
  const Outcome run = Springtune("solve /nonexistent/springtune/task.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(ParseOrFail(run.err)["error"]["code"], "io_error");
}

json Example(const std::string& name) {
  return ParseOrFail(ReadFile(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name));
}

TEST(CliSolveTest, UnreachablePointIsInfeasible) {
  json task = Example("pick_and_place_cartesian.json");
  task["trajectory"]["optimize"]["waypoints"][1]["point"] = {0.3, 0.0};  // the arm reaches 0.2 m
  const TempFile file(task.dump());
  const Outcome run = Springtune("solve " + Quote(file.path()));
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(run.out.empty()) << run.out;
  const json error = ParseOrFail(run.err);
  EXPECT_EQ(error["error"]["code"], "infeasible");
  EXPECT_EQ(error["error"]["path"], "/trajectory/optimize/waypoints/1");
  EXPECT_NE(error["error"]["message"].get<std::string>().find("reach"), std::string::npos) << error;
}

TEST(CliSolveTest, WaypointOutsideTheJointLimitsIsInfeasible) {
  json task = Example("table3_sea_j2_optimize.json");
  task["trajectory"]["optimize"]["joint_limits"] =
      json::parse(R"([{"min": -3, "max": 3}, {"min": -1.5, "max": 1.8}])");  // q2(0) = -1.7
  const TempFile file(task.dump());
  const Outcome run = Springtune("solve " + Quote(file.path()));
  EXPECT_EQ(run.exit_code, 2);
  const json error = ParseOrFail(run.err);
  EXPECT_EQ(error["error"]["code"], "infeasible");
  EXPECT_EQ(error["error"]["path"], "/trajectory/optimize/waypoints/0");
}

// The result's fourier block, resubmitted as a fourier task, gives the same springs and indices.
TEST(CliSolveTest, FourierBlockResubmits) {
  const json task = Example("table3_sea_j2_optimize.json");
  const Outcome optimized = Springtune("solve " + Quote(std::string(SPRINGTUNE_SOURCE_DIR) +
                                                        "/examples/table3_sea_j2_optimize.json"));
  ASSERT_EQ(optimized.exit_code, 0) << optimized.err;
  const json result = ParseOrFail(optimized.out);

  json again = task;
  again["trajectory"] = {{"fourier", result["fourier"]}};
  const TempFile file(again.dump());
  const Outcome run = Springtune("solve " + Quote(file.path()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json fourier = ParseOrFail(run.out);
  EXPECT_EQ(fourier["solver"]["status"], "solved");
  for (const char* index : {"J1", "J2", "JT"}) {
    EXPECT_LT(
        Relative(fourier["indices"][index].get<double>(), result["indices"][index].get<double>()),
        1e-9)
        << index;
  }
  EXPECT_EQ(fourier["stiffness"].size(), result["stiffness"].size());
  for (std::size_t j = 0; j < result["stiffness"].size(); ++j) {
    EXPECT_LT(Relative(fourier["stiffness"][j].get<double>(), result["stiffness"][j].get<double>()),
              1e-9);
  }
}

TEST(CliSolveTest, ProgressPrintsOneLinePerIteration) {
  json task = Example("table3_sea_j2_optimize.json");
  task["trajectory"]["optimize"]["harmonics"] = 3;
  const TempFile file(task.dump());
  const Outcome quiet = Springtune("solve " + Quote(file.path()));
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_TRUE(quiet.err.empty()) << quiet.err;

  const Outcome run = Springtune("solve --progress " + Quote(file.path()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const json result = ParseOrFail(run.out);
  // The line `submit --wait` prints for a progress event: one format for both.
  const std::regex line(R"(harmonics [13] iteration \d+ objective \S+ infeasibility \S+)");
  std::istringstream lines(run.err);
  std::string text;
  int count = 0;
  while (std::getline(lines, text)) {
    EXPECT_TRUE(std::regex_match(text, line)) << text;
    ++count;
  }
  EXPECT_GT(count, 0);
  EXPECT_GE(count, result["solver"]["iterations"].get<int>());
  // The best sinusoid, then 3 harmonics; the better of the two is the result.
  EXPECT_GE(result["solver"]["harmonics"].get<int>(), 1);
  EXPECT_LE(result["solver"]["harmonics"].get<int>(), 3);
}

TEST(CliSolveTest, HelpAndVersion) {
  for (const char* args : {"--help", "help", "-h"}) {
    const Outcome run = Springtune(args);
    EXPECT_EQ(run.exit_code, 0) << args;
    EXPECT_NE(run.out.find("usage: springtune"), std::string::npos) << args;
  }
  const Outcome version = Springtune("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("springtune ", 0), 0u) << version.out;
}

TEST(CliSolveTest, BadUsageExitsTwoWithUsageOnStderr) {
  for (const char* args :
       {"", "solve", "solve a.json b.json", "solve --progress", "solve --fast a.json"}) {
    const Outcome run = Springtune(args);
    EXPECT_EQ(run.exit_code, 2) << args;
    EXPECT_TRUE(run.out.empty()) << args;
    EXPECT_NE(run.err.find("usage: springtune"), std::string::npos) << args;
  }
}

// Issue 15: a mistyped command gets one line with the nearest command, not the usage.
TEST(CliSolveTest, AMistypedCommandSuggestsTheNearestOne) {
  const Outcome run = Springtune("sovle x.json");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("did you mean \"solve\""), std::string::npos) << run.err;
  EXPECT_EQ(run.err.find("usage:"), std::string::npos) << run.err;
  const Outcome far = Springtune("frobnicate");
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_NE(far.err.find("unknown command \"frobnicate\""), std::string::npos) << far.err;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  return cells;
}

// `--format csv` writes the result's samples with the contract's header (joint names for a URDF
// robot), every number at full precision: parsed back, they are the JSON document's.
TEST(CliSolveTest, FormatCsvParsesBackIntoTheResultsSamples) {
  for (const char* name : {"table2_sea_j1.json", "urdf_three_dof_fourier.json"}) {
    const std::string file = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name;
    const Outcome as_json = Springtune("solve " + Quote(file));
    ASSERT_EQ(as_json.exit_code, 0) << as_json.err;
    const json result = ParseOrFail(as_json.out);
    const Outcome csv = Springtune("solve --format csv " + Quote(file));
    ASSERT_EQ(csv.exit_code, 0) << csv.err;
    std::istringstream lines(csv.out);
    std::string line;
    std::getline(lines, line);
    const std::vector<std::string> header = SplitCsv(line);
    const json& names = result["joint_names"];
    const std::size_t n = names.size();
    ASSERT_EQ(header.size(), 1 + 5 * n) << line;
    EXPECT_EQ(header[0], "t");
    const bool urdf = std::string(name).rfind("urdf", 0) == 0;
    for (std::size_t j = 0; j < n; ++j) {
      const std::string suffix = urdf ? "_" + names[j].get<std::string>() : std::to_string(j + 1);
      EXPECT_EQ(header[1 + j], "q" + suffix);
      EXPECT_EQ(header[1 + n + j], "qd" + suffix);
      EXPECT_EQ(header[1 + 2 * n + j], "qdd" + suffix);
      EXPECT_EQ(header[1 + 3 * n + j], "theta" + suffix);
      EXPECT_EQ(header[1 + 4 * n + j], "tau" + suffix);
    }
    const json& traj = result["trajectory"];
    std::size_t k = 0;
    while (std::getline(lines, line)) {
      const std::vector<std::string> cells = SplitCsv(line);
      ASSERT_EQ(cells.size(), header.size());
      EXPECT_EQ(std::stod(cells[0]), traj["t"][k].get<double>());
      const char* keys[] = {"q", "qd", "qdd", "theta", "tau"};
      for (std::size_t b = 0; b < 5; ++b) {
        for (std::size_t j = 0; j < n; ++j) {
          EXPECT_EQ(std::stod(cells[1 + b * n + j]), traj[keys[b]][j][k].get<double>())
              << name << " " << keys[b] << " joint " << j + 1 << " sample " << k;
        }
      }
      ++k;
    }
    EXPECT_EQ(k, traj["t"].size()) << name;
  }
}

// `--format summary`: the springs (flagged on a bound), the indices, the savings and the
// comparison as an aligned table whose figures are the document's.
TEST(CliSolveTest, FormatSummaryShowsSpringsIndicesAndTheComparison) {
  json task = Example("table2_sea_j1.json");
  // A narrow range above the optimum: the springs end on their lower bound.
  for (auto& joint : task["actuator"]["joints"]) joint["stiffness"] = {{"min", 0.9}, {"max", 1.2}};
  const TempFile file(task.dump());
  const json result = ParseOrFail(Springtune("solve " + Quote(file.path())).out);
  const Outcome run = Springtune("solve --format summary " + Quote(file.path()));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("solver solved"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("on its lower bound K_min"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("savings vs rigid:"), std::string::npos) << run.out;
  for (const json& entry : result["comparison"]) {
    const std::string label = entry["label"];
    std::smatch m;
    ASSERT_TRUE(std::regex_search(run.out, m, std::regex("\\n  " + label + R"(\s+(\S+)\s+(\S+))")))
        << label << "\n"
        << run.out;
    const double j1 = entry["indices"]["J1"], j2 = entry["indices"]["J2"];
    EXPECT_NEAR(std::stod(m[1]), j1, 1e-5 * j1) << label;
    EXPECT_NEAR(std::stod(m[2]), j2, 1e-5 * j2) << label;
  }
  // The bound is a warning of the result too, and the summary shows the warnings.
  bool warned = false;
  for (const json& w : result["warnings"]) {
    warned = warned || w.get<std::string>().find("lower bound") != std::string::npos;
  }
  EXPECT_TRUE(warned) << result["warnings"];
  EXPECT_NE(run.out.find("warnings:"), std::string::npos) << run.out;
}

// Finding 8: a Fourier trajectory in degrees, and a robot in grams and millimetres, solve (exit
// 0) with warnings that name the likely slip; joints and links counted from 1.
TEST(CliSolveTest, DegreesGramsAndMillimetresAreWarned) {
  json degrees = Example("table2_sea_j1.json");
  degrees["trajectory"]["fourier"]["joints"][0] = {
      {"offset", 30.0}, {"cos", json::array({45.0})}, {"sin", json::array({0.0})}};
  const TempFile degrees_file(degrees.dump());
  const Outcome d = Springtune("solve " + Quote(degrees_file.path()));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  const json dw = ParseOrFail(d.out)["warnings"];
  ASSERT_FALSE(dw.empty());
  EXPECT_NE(dw[0].get<std::string>().find("joint 1"), std::string::npos) << dw;
  EXPECT_NE(dw.dump().find("degrees?"), std::string::npos) << dw;
  EXPECT_EQ(dw.dump().find("joint 2 reaches"), std::string::npos) << dw;  // joint 2 is in rad

  // The issue's slip: the Table II arm in millimetres and grams (J1 of order 1e31 on main, exit
  // 0 and no word). Its masses become 450 and 50 "kg", under the 500 kg mark: the lengths say it.
  json grams = Example("table2_sea_j1.json");
  for (auto& link : grams["robot"]["links"]) {
    for (const char* key : {"length", "com", "mass"}) link[key] = link[key].get<double>() * 1000.0;
  }
  const TempFile grams_file(grams.dump());
  const Outcome g = Springtune("solve " + Quote(grams_file.path()));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  const std::string gw = ParseOrFail(g.out)["warnings"].dump();
  EXPECT_NE(gw.find("link 1: length 100 m, over 5 m: millimetres?"), std::string::npos) << gw;
  EXPECT_NE(gw.find("link 2: length 100 m"), std::string::npos) << gw;
  // A 0.9 kg link written in grams is over the mark.
  json heavy = Example("table2_sea_j1.json");
  heavy["robot"]["links"][1]["mass"] = 900.0;
  const TempFile heavy_file(heavy.dump());
  const Outcome h = Springtune("solve " + Quote(heavy_file.path()));
  ASSERT_EQ(h.exit_code, 0) << h.err;
  const std::string hw = ParseOrFail(h.out)["warnings"].dump();
  EXPECT_NE(hw.find("link 2: mass 900 kg, over 500 kg: grams?"), std::string::npos) << hw;
  EXPECT_EQ(hw.find("link 1: mass"), std::string::npos) << hw;
  // The examples themselves are plausible: no unit warnings.
  const Outcome plain = Springtune(
      "solve " + Quote(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j1.json"));
  const std::string pw = ParseOrFail(plain.out)["warnings"].dump();
  EXPECT_EQ(pw.find("?"), std::string::npos) << pw;
}

}  // namespace
