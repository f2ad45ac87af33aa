// The dashboard in a real browser (issue 6): each test starts the real springtuned (with
// tokens, one worker and the assembled dashboard), then runs one node scenario
// (tests/dashboard/scenarios/NAME.mjs, through scenario.mjs) that drives headless Chromium
// through playwright-core and checks the page against the API. The scenario's output and the
// daemon's log are printed when it fails; its screenshots are kept in
// build/tests/dashboard/artifacts. node, Chromium and playwright-core are prerequisites:
// without them the tests fail (scripts/setup.sh installs them), they never skip.
#include <arpa/inet.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.hpp"
#include "sim_arm_process.hpp"

namespace springtune {
namespace {

using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;
using springtune::testing::SimArmProcess;
using Clock = std::chrono::steady_clock;

constexpr const char* kChromium = "/usr/bin/chromium";
constexpr const char* kAdminToken = "admintok";
constexpr const char* kReadToken = "readtok";
constexpr const char* kDriverToken = "drvtok";
constexpr auto kScenarioTimeout = std::chrono::seconds(200);

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

bool Executable(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode) && access(path.c_str(), X_OK) == 0;
}

// The node to run: SPRINGTUNE_NODE when set (the dashboard_debian_node18 tests set it to
// build/tests/dashboard/debian-node, Debian 12's Node.js 18), else node on PATH (or in the
// usual places); empty when there is none.
std::string FindNode() {
  const char* chosen = std::getenv("SPRINGTUNE_NODE");
  if (chosen != nullptr && *chosen != '\0') return Executable(chosen) ? chosen : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && Executable(dir + "/node")) return dir + "/node";
  }
  for (const char* p : {"/usr/bin/node", "/usr/local/bin/node"}) {
    if (Executable(p)) return p;
  }
  return "";
}

struct HttpAnswer {
  int status = 0;  // 0: no answer
  std::string body;
  std::string error;
};

std::string Dechunk(const std::string& body) {
  std::string out;
  std::size_t at = 0;
  while (at < body.size()) {
    const auto eol = body.find("\r\n", at);
    if (eol == std::string::npos) break;
    const std::size_t size = std::stoul(body.substr(at, eol - at), nullptr, 16);
    if (size == 0) break;
    out += body.substr(eol + 2, size);
    at = eol + 2 + size + 2;
  }
  return out;
}

// A GET over loopback (HTTP/1.1, Connection: close), enough to wait for the daemon.
HttpAnswer HttpGet(const std::string& url, const std::string& target,
                   const std::string& token = "") {
  HttpAnswer answer;
  const std::string prefix = "http://";
  const std::string hostport = url.substr(url.find(prefix) == 0 ? prefix.size() : 0);
  const auto colon = hostport.rfind(':');
  if (colon == std::string::npos) {
    answer.error = "no port in " + url;
    return answer;
  }
  const std::string host = hostport.substr(0, colon);
  const int port = std::atoi(hostport.substr(colon + 1).c_str());
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) {
    answer.error = "socket failed";
    return answer;
  }
  timeval tv{5, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (inet_pton(AF_INET, host.c_str(), &addr.sin_addr) != 1 ||
      connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    close(fd);
    answer.error = "cannot connect to " + hostport;
    return answer;
  }
  std::string request = "GET " + target + " HTTP/1.1\r\nHost: " + hostport + "\r\n";
  if (!token.empty()) request += "Authorization: Bearer " + token + "\r\n";
  request += "Connection: close\r\n\r\n";
  if (send(fd, request.data(), request.size(), MSG_NOSIGNAL) !=
      static_cast<ssize_t>(request.size())) {
    close(fd);
    answer.error = "send failed";
    return answer;
  }
  std::string raw;
  char buffer[4096];
  for (;;) {
    const ssize_t n = recv(fd, buffer, sizeof buffer, 0);
    if (n <= 0) break;
    raw.append(buffer, static_cast<std::size_t>(n));
  }
  close(fd);
  const auto head_end = raw.find("\r\n\r\n");
  if (raw.rfind("HTTP/1.", 0) != 0 || head_end == std::string::npos) {
    answer.error = "not an HTTP answer: " + raw.substr(0, 200);
    return answer;
  }
  answer.status = std::atoi(raw.substr(9, 3).c_str());
  std::string head = raw.substr(0, head_end);
  for (auto& c : head) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  answer.body = raw.substr(head_end + 4);
  if (head.find("transfer-encoding: chunked") != std::string::npos)
    answer.body = Dechunk(answer.body);
  return answer;
}

class DashboardBrowserTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = MakeTempDir("dashboard");
    std::filesystem::create_directories(root_ + "/data");
    tokens_ = root_ + "/tokens";
    std::ofstream(tokens_) << kAdminToken << " admin\n"
                           << kReadToken << " read\n"
                           << kDriverToken << " driver\n";
    daemon_ = std::make_unique<DaemonProcess>(root_ + "/data");
  }

  void TearDown() override {
    if (HasFailure()) {
      std::cerr << "--- springtuned log ---\n" << daemon_->Log();
      if (arm_) std::cerr << "--- springtune-sim-arm log ---\n" << arm_->Log();
    }
    if (arm_) arm_->Stop();
    arm_.reset();
    daemon_.reset();
    std::filesystem::remove_all(root_);
  }

  // The prerequisites; a message naming what is missing, or empty.
  static std::string MissingPrerequisites(std::string* node) {
    std::string missing;
    *node = FindNode();
    if (node->empty()) {
      const char* chosen = std::getenv("SPRINGTUNE_NODE");
      missing += chosen != nullptr && *chosen != '\0'
                     ? std::string(" node (SPRINGTUNE_NODE=") + chosen + " is not executable);"
                     : std::string(" node (not on PATH);");
    }
    if (!Executable(kChromium)) missing += std::string(" ") + kChromium + ";";
    if (!std::filesystem::exists(std::string(PLAYWRIGHT_PATH) + "/playwright-core/package.json")) {
      missing += std::string(" playwright-core (in ") + PLAYWRIGHT_PATH + ");";
    }
    if (missing.empty()) return "";
    return "the browser tests need node, Chromium and playwright-core; missing:" + missing +
           " scripts/setup.sh installs them";
  }

  // Starts the daemon and waits until it answers /healthz and serves the dashboard at /.
  void StartDaemon() {
    url_ = daemon_->Start({"--tokens", tokens_, "--workers", "1", "--dashboard", DASHBOARD_DIR});
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    HttpAnswer health;
    while (Clock::now() < deadline) {
      health = HttpGet(url_, "/healthz");
      if (health.status == 200) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_EQ(health.status, 200) << "springtuned at " << url_
                                  << " never answered GET /healthz 200: " << health.error
                                  << health.body;
    const HttpAnswer index = HttpGet(url_, "/");
    ASSERT_EQ(index.status, 200) << "springtuned does not serve the dashboard from "
                                 << DASHBOARD_DIR << " at GET /: " << index.error
                                 << index.body.substr(0, 500);
  }

  void StartArm(const std::string& name) {
    arm_ = std::make_unique<SimArmProcess>(
        root_ + "/sim-arm.log",
        std::vector<std::string>{
            "--server", url_, "--name", name, "--arm",
            std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table3_sea_j2_optimize.json", "--token",
            kDriverToken});
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    std::string last;
    while (Clock::now() < deadline) {
      const HttpAnswer list = HttpGet(url_, "/v1/drivers", kAdminToken);
      last = std::to_string(list.status) + " " + list.error + list.body;
      if (list.status == 200) {
        const auto doc = nlohmann::json::parse(list.body, nullptr, false);
        if (doc.is_array()) {
          for (const auto& d : doc) {
            if (d.value("name", "") == name) return;
          }
        }
      }
      ASSERT_TRUE(arm_->Running()) << "springtune-sim-arm ended:\n" << arm_->Log();
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    FAIL() << "GET /v1/drivers never listed " << name << "; last answer: " << last;
  }

  // Runs `node scenario.mjs NAME`; its exit code (-1 when it had to be killed).
  int RunNode(const std::string& node, const std::string& name, std::string* output) {
    const std::string out_file = root_ + "/scenario-" + name + ".log";
    const std::map<std::string, std::string> env = {
        {"SPRINGTUNE_URL", url_},
        {"SPRINGTUNE_ADMIN_TOKEN", kAdminToken},
        {"SPRINGTUNE_READ_TOKEN", kReadToken},
        {"SPRINGTUNE_DRIVER_TOKEN", kDriverToken},
        {"SPRINGTUNE_EXAMPLES", std::string(SPRINGTUNE_SOURCE_DIR) + "/examples"},
        {"PLAYWRIGHT_PATH", PLAYWRIGHT_PATH},
        {"CHROMIUM", kChromium},
        {"ARTIFACTS", ARTIFACTS_DIR},
    };
    const pid_t pid = fork();
    if (pid == 0) {
      setpgid(0, 0);  // its own group: a hung run is killed with its browser
      const int fd = open(out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, 1);
      dup2(fd, 2);
      for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
      std::vector<std::string> args = {node, SCENARIO_SCRIPT, name};
      std::vector<char*> raw;
      for (auto& a : args) raw.push_back(a.data());
      raw.push_back(nullptr);
      execv(raw[0], raw.data());
      _exit(127);
    }
    setpgid(pid, pid);
    const auto start = Clock::now();
    int status = 0;
    int code = -1;
    for (;;) {
      if (waitpid(pid, &status, WNOHANG) == pid) {
        code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (Clock::now() - start > kScenarioTimeout) {
        kill(-pid, SIGKILL);
        waitpid(pid, &status, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    *output = ReadFile(out_file);
    if (code == -1) *output += "\n(the scenario was killed after 200 s)";
    const auto seconds = std::chrono::duration<double>(Clock::now() - start).count();
    std::cout << "node scenario " << name << ": exit " << code << " after " << seconds << " s"
              << (code == 0 ? "\n" + *output : std::string("\n")) << std::flush;
    return code;
  }

  // The whole test: prerequisites, daemon (and arm), scenario.
  void Scenario(const std::string& name, const std::string& arm = "") {
    std::string node;
    const std::string missing = MissingPrerequisites(&node);
    ASSERT_TRUE(missing.empty()) << missing;
    ASSERT_NO_FATAL_FAILURE(StartDaemon());
    if (!arm.empty()) {
      ASSERT_NO_FATAL_FAILURE(StartArm(arm));
    }
    std::string output;
    const int code = RunNode(node, name, &output);
    EXPECT_EQ(code, 0) << "the browser scenario " << name << " failed (screenshots in "
                       << ARTIFACTS_DIR << "):\n"
                       << output;
    if (!arm.empty()) {
      EXPECT_TRUE(arm_->Running()) << "springtune-sim-arm ended during the scenario";
    }
  }

  std::string root_, tokens_, url_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::unique_ptr<SimArmProcess> arm_;
};

TEST_F(DashboardBrowserTest, SubmitTableIIIThroughTheForm) {
  Scenario("SubmitTableIIIThroughTheForm");
}

TEST_F(DashboardBrowserTest, BadFieldShowsItsErrorBesideIt) {
  Scenario("BadFieldShowsItsErrorBesideIt");
}

TEST_F(DashboardBrowserTest, ReadTokenHidesTheControls) { Scenario("ReadTokenHidesTheControls"); }

TEST_F(DashboardBrowserTest, DispatchToASimArmShowsItsReport) {
  Scenario("DispatchToASimArmShowsItsReport", "sim1");
}

TEST_F(DashboardBrowserTest, TheJobListIsLive) { Scenario("TheJobListIsLive"); }

// Issue 15: the paper's Table IV from one job on its page, the task read back and resubmitted.
TEST_F(DashboardBrowserTest, RunsOnTheArmCompareSpringSets) {
  Scenario("RunsOnTheArmCompareSpringSets", "sim1");
}

TEST_F(DashboardBrowserTest, SubmitUrdfThroughTheForm) { Scenario("SubmitUrdfThroughTheForm"); }

}  // namespace
}  // namespace springtune
