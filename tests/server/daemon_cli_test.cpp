// The springtune CLI against the real daemon (contract.md "Programs"): submit --wait prints
// what solve prints, with plain progress lines on a non-terminal stderr; status, result,
// cancel, list and watch; exit codes 0, 1, 2 and 3.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

#include "daemon_process.hpp"

namespace springtune {
namespace {

using nlohmann::json;
using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

class DaemonCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = MakeTempDir("cli");
    daemon_ = std::make_unique<DaemonProcess>(data_);
  }
  void TearDown() override {
    if (HasFailure()) std::cerr << daemon_->Log();
    daemon_.reset();
    std::filesystem::remove_all(data_);
  }
  // Runs `springtune ARGS --server URL` (solve: no server) with stdout and stderr captured in
  // files.
  CliRun Cli(const std::string& args) const {
    const std::string out = data_ + "/out", err = data_ + "/err";
    const bool local = args.rfind("solve ", 0) == 0;
    const std::string command = std::string(SPRINGTUNE_CLI) + " " + args +
                                (local ? "" : " --server " + url_) + " > " + out + " 2> " + err;
    CliRun r;
    const int status = std::system(command.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Read(out);
    r.err = Read(err);
    return r;
  }
  static std::string Read(const std::string& path) {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }
  static std::string ExamplePath(const std::string& name) {
    return std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name;
  }
  static json WithoutTimes(json r) {
    r["solver"].erase("time_ms");
    r["solver"].erase("optimizer_time_ms");
    return r;
  }

  std::string data_, url_;
  std::unique_ptr<DaemonProcess> daemon_;
};

TEST_F(DaemonCliTest, SubmitWaitPrintsWhatSolvePrintsWithPlainProgressLines) {
  url_ = daemon_->Start({"--workers", "1"});
  const std::string task = ExamplePath("table3_sea_j2_optimize.json");
  const CliRun remote = Cli("submit " + task + " --wait");
  ASSERT_EQ(remote.exit_code, 0) << remote.err;
  const CliRun local = Cli("solve " + task);
  ASSERT_EQ(local.exit_code, 0) << local.err;
  EXPECT_EQ(WithoutTimes(json::parse(remote.out)), WithoutTimes(json::parse(local.out)));
  // Not a terminal: one plain line per event, no carriage returns.
  EXPECT_EQ(remote.err.find('\r'), std::string::npos);
  EXPECT_NE(remote.err.find("succeeded"), std::string::npos) << remote.err;
}

// Issue 15, finding 10: `solve --progress` and `submit --wait` print a progress event as one
// line of one format, the same lines for the same task; `springtune-worker --help` prints its
// usage.
TEST_F(DaemonCliTest, OneProgressLineFormatAndTheWorkersUsage) {
  url_ = daemon_->Start({"--workers", "1"});
  const std::string task = ExamplePath("table3_sea_j2_optimize.json");
  const std::regex progress(R"(harmonics \d+ iteration \d+ objective \S+ infeasibility \S+)");
  const auto lines = [&](const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
      if (std::regex_match(line, progress)) out.push_back(line);
    }
    return out;
  };
  const CliRun local = Cli("solve --progress " + task);
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const CliRun remote = Cli("submit " + task + " --wait");
  ASSERT_EQ(remote.exit_code, 0) << remote.err;
  const std::vector<std::string> solved = lines(local.err);
  ASSERT_GT(solved.size(), 5u) << local.err;
  EXPECT_EQ(lines(remote.err), solved) << remote.err;

  const std::string worker =
      std::filesystem::path(SPRINGTUNED).parent_path().string() + "/springtune-worker";
  const std::string out = data_ + "/worker-help";
  const int status = std::system((worker + " --help > " + out + " 2>&1").c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 0);
  EXPECT_EQ(Read(out).rfind("usage: springtune-worker", 0), 0u) << Read(out);
}

TEST_F(DaemonCliTest, StatusResultListAndCancel) {
  url_ = daemon_->Start({"--workers", "0"});
  const CliRun submitted = Cli("submit " + ExamplePath("table2_sea_j2.json"));
  ASSERT_EQ(submitted.exit_code, 0) << submitted.err;
  const std::string id = json::parse(submitted.out)["id"];
  const CliRun status = Cli("status " + id);
  EXPECT_EQ(status.exit_code, 0);
  EXPECT_EQ(json::parse(status.out)["status"], "queued");
  EXPECT_EQ(Cli("result " + id).exit_code, 3);  // not finished
  const CliRun list = Cli("list --limit 5");
  EXPECT_EQ(json::parse(list.out)["jobs"][0]["id"], id);
  const CliRun cancelled = Cli("cancel " + id);
  EXPECT_EQ(cancelled.exit_code, 0) << cancelled.err;
  EXPECT_EQ(json::parse(cancelled.out)["status"], "cancelled");
  const CliRun again = Cli("cancel " + id);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_EQ(json::parse(again.err)["error"]["code"], "conflict");
  EXPECT_EQ(Cli("result " + id).exit_code, 1);
}

TEST_F(DaemonCliTest, AnInvalidTaskExits2WithTheErrorDocumentAndAnUnknownJob1) {
  url_ = daemon_->Start({"--workers", "0"});
  const std::string bad = data_ + "/bad.json";
  json task = json::parse(Read(ExamplePath("table2_sea_j2.json")));
  task["index"] = "J9";
  std::ofstream(bad) << task.dump();
  const CliRun r = Cli("submit " + bad);
  EXPECT_EQ(r.exit_code, 2);
  const json error = json::parse(r.err)["error"];
  EXPECT_EQ(error["path"], "/index");
  const CliRun unknown = Cli("status 0123456789abcdef0123456789abcdef");
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_EQ(json::parse(unknown.err)["error"]["code"], "not_found");
}

TEST_F(DaemonCliTest, NoDaemonIsATransportErrorNamingTheServer) {
  url_ = "http://127.0.0.1:1";
  const CliRun r = Cli("status abc");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("127.0.0.1:1"), std::string::npos) << r.err;
}

// The README's configuration reference has a row for every flag of `springtuned --help`, with
// its variable, and no row for a flag the daemon does not take.
TEST(ConfigurationReferenceTest, TheReadmeListsEveryFlagOfTheDaemonAndNoOther) {
  FILE* pipe = popen((std::string(SPRINGTUNED) + " --help").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string help;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) {
    help.append(buffer.data(), n);
  }
  ASSERT_EQ(pclose(pipe), 0);
  std::set<std::string> flags;
  const std::regex flag_line(R"(^  --([a-z-]+) )");
  std::istringstream lines(help);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, flag_line)) flags.insert(m[1]);
  }
  ASSERT_GE(flags.size(), 15u) << help;

  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/README.md");
  std::string readme((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t begin = readme.find("## Configuration reference");
  ASSERT_NE(begin, std::string::npos);
  const std::string section = readme.substr(begin, readme.find("\n## ", begin + 1) - begin);
  std::set<std::string> rows;
  const std::regex row(R"(\| `--([a-z-]+)[^`]*` \| `([A-Z_]+)` \|)");
  for (auto it = std::sregex_iterator(section.begin(), section.end(), row);
       it != std::sregex_iterator(); ++it) {
    std::string variable = "SPRINGTUNED_" + (*it)[1].str();
    std::transform(variable.begin(), variable.end(), variable.begin(),
                   [](unsigned char c) { return c == '-' ? '_' : std::toupper(c); });
    EXPECT_EQ((*it)[2].str(), variable) << "the row of --" << (*it)[1];
    rows.insert((*it)[1]);
  }
  EXPECT_EQ(rows, flags);
}

}  // namespace
}  // namespace springtune
