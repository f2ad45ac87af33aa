// The real springtune binary: every example solves with exit 0 and a result carrying the
// contract's fields; invalid tasks exit 2 with the error document on stderr; stdin works.
// Runs the program through /bin/sh (popen) with stderr redirected to a temporary file, so that
// stdout and stderr are read separately.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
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

class ExampleTest : public ::testing::TestWithParam<std::string> {};

TEST_P(ExampleTest, SolvesWithTheContractFields) {
  const std::string file = GetParam();
  const json task = ParseOrFail(ReadFile(file));
  const std::size_t dof = task["robot"]["links"].size();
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
  EXPECT_EQ(result["solver"]["status"], "solved");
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

TEST(CliSolveTest, OptimizeIsUnsupportedForNow) {
  json task = ParseOrFail(ContractExample());
  task["trajectory"] = json::parse(R"({"optimize": {"period": 6.283, "waypoints": []}})");
  const TempFile file(task.dump());
  const Outcome run = Springtune("solve " + Quote(file.path()));
  EXPECT_EQ(run.exit_code, 2);
  const json error = ParseOrFail(run.err);
  EXPECT_EQ(error["error"]["code"], "unsupported");
  EXPECT_EQ(error["error"]["path"], "/trajectory/optimize");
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
  for (const char* args : {"", "frobnicate", "solve", "solve a.json b.json"}) {
    const Outcome run = Springtune(args);
    EXPECT_EQ(run.exit_code, 2) << args;
    EXPECT_TRUE(run.out.empty()) << args;
    EXPECT_NE(run.err.find("usage: springtune"), std::string::npos) << args;
  }
}

}  // namespace
