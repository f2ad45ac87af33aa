// The springtune CLI's arm commands against the real daemon and a real springtune-sim-arm:
// `drivers` lists the connected arms, `dispatch ID --driver NAME [--cycles N] [--wait]` runs a
// job's reference on one (exit 0 with the completed execution, 1 when the arm refuses it),
// `execution EID` shows the run; an unknown driver is a 404 on stderr, a dispatch without
// --driver a usage error (exit 2).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "daemon_with_arms.hpp"

namespace springtune {
namespace {

using nlohmann::json;
using springtune::testing::SimArmProcess;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

using springtune::testing::ExamplePath;

class CliDispatchTest : public springtune::testing::DaemonWithArmsTest {
 protected:
  CliDispatchTest() : DaemonWithArmsTest("cli-dispatch") {}
  void SetUp() override {
    DaemonWithArmsTest::SetUp();
    url_ = daemon_->Start({"--workers", "1"});
  }
  CliRun Cli(const std::string& args) const {
    const std::string out = data_ + "/out", err = data_ + "/err";
    const std::string command =
        std::string(SPRINGTUNE_CLI) + " " + args + " --server " + url_ + " > " + out + " 2> " + err;
    CliRun r;
    const int status = std::system(command.c_str());
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = Read(out);
    r.err = Read(err);
    return r;
  }
  void StartArm(const std::string& name, const std::string& example) {
    StartSimArm(name, ExamplePath(example));
  }
  // `springtune drivers` until it lists every name in `names`.
  json WaitDrivers(const std::vector<std::string>& names) {
    json list;
    for (int i = 0; i < 400; ++i) {
      const CliRun r = Cli("drivers");
      if (r.exit_code == 0) {
        list = json::parse(r.out);
        std::size_t found = 0;
        for (const std::string& name : names) {
          for (const auto& d : list) found += d["name"] == name ? 1 : 0;
        }
        if (found == names.size()) return list;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ADD_FAILURE() << "springtune drivers never listed every arm: " << list.dump();
    return list;
  }
  std::string SucceededJob(const std::string& example) {
    const CliRun r = Cli("submit " + ExamplePath(example) + " --wait");
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const std::string id = Cli("list --limit 1").out;
    return json::parse(id)["jobs"][0]["id"];
  }
};

TEST_F(CliDispatchTest, DriversDispatchWaitAndExecutionRunAJobOnTheArm) {
  StartArm("arm-1", "table2_sea_j2.json");
  const json drivers = WaitDrivers({"arm-1"});
  ASSERT_EQ(drivers.size(), 1u);
  EXPECT_EQ(drivers[0]["joints"], 2);
  EXPECT_EQ(drivers[0]["state"], "idle");
  const std::string job = SucceededJob("table2_sea_j2.json");

  const CliRun sent = Cli("dispatch " + job + " --driver arm-1 --cycles 2 --wait");
  ASSERT_EQ(sent.exit_code, 0) << sent.err;
  const json execution = json::parse(sent.out);
  EXPECT_EQ(execution["status"], "completed");
  EXPECT_EQ(execution["job"], job);
  EXPECT_EQ(execution["cycles"], 2);
  const json& report = execution["report"];
  ASSERT_TRUE(report.is_object()) << sent.out;
  const double measured = report["measured"]["J2"], predicted = report["predicted"]["J2"];
  EXPECT_NEAR(measured / predicted, 1.0, 0.02);

  const CliRun shown = Cli("execution " + execution["id"].get<std::string>());
  ASSERT_EQ(shown.exit_code, 0) << shown.err;
  EXPECT_EQ(json::parse(shown.out)["report"], report);

  // Without --wait: the daemon's 202, the execution to follow.
  const CliRun queued = Cli("dispatch " + job + " --driver arm-1");
  ASSERT_EQ(queued.exit_code, 0) << queued.err;
  EXPECT_EQ(json::parse(queued.out)["status"], "dispatched");
}

TEST_F(CliDispatchTest, ARefusalExitsOneAndBadArgumentsAreNamed) {
  StartArm("one-link", "fig3_single_joint.json");
  WaitDrivers({"one-link"});
  const std::string job = SucceededJob("table2_sea_j2.json");

  const CliRun refused = Cli("dispatch " + job + " --driver one-link --wait");
  EXPECT_EQ(refused.exit_code, 1) << refused.out << refused.err;
  EXPECT_EQ(json::parse(refused.out)["status"], "refused");
  EXPECT_NE(refused.err.find("joint_count"), std::string::npos) << refused.err;

  const CliRun unknown = Cli("dispatch " + job + " --driver nobody");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("not_found"), std::string::npos) << unknown.err;

  const CliRun usage = Cli("dispatch " + job);
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("--driver"), std::string::npos) << usage.err;

  const CliRun no_execution = Cli("execution 0123456789abcdef");
  EXPECT_NE(no_execution.exit_code, 0);
  EXPECT_NE(no_execution.err.find("not_found"), std::string::npos) << no_execution.err;
}

// Issue 15's human output against the daemon: options before the command, `list` as a table of
// local times with the failed job marked, `result --format csv` parsed back into the result's
// samples, `dispatch --springs rigid` and `executions` as the measured-vs-predicted table, the
// execution summary parsed back, `telemetry --csv` with the reference columns, `task` byte-equal.
TEST_F(CliDispatchTest, HumanOutputOfTheDaemonCommandsParsesBack) {
  StartArm("arm-1", "table2_sea_j1.json");
  WaitDrivers({"arm-1"});
  const std::string job = SucceededJob("table2_sea_j1.json");
  // A failed job, for the list (an unreachable Cartesian waypoint).
  json bad = json::parse(Read(ExamplePath("three_link_optimize.json")));
  bad["trajectory"]["optimize"]["waypoints"][0]["point"] = {9.0, 9.0};
  const std::string bad_file = data_ + "/bad.json";
  std::ofstream(bad_file) << bad.dump();
  Cli("submit " + bad_file + " --wait");

  // The global option before the command (Cli appends another --server after it, the same).
  const std::string before = std::string(SPRINGTUNE_CLI) + " --server " + url_ +
                             " list --format summary > " + data_ + "/list 2>&1";
  ASSERT_EQ(std::system(before.c_str()), 0) << Read(data_ + "/list");
  const std::string table = Read(data_ + "/list");
  std::istringstream lines(table);
  std::string header, first, second;
  std::getline(lines, header);
  std::getline(lines, first);
  std::getline(lines, second);
  EXPECT_EQ(header.rfind("id", 0), 0u) << table;
  EXPECT_NE(header.find("created"), std::string::npos) << table;
  EXPECT_NE(first.find("FAILED"), std::string::npos) << table;  // newest first
  EXPECT_EQ(second.rfind(job, 0), 0u) << table;
  EXPECT_NE(second.find("succeeded"), std::string::npos) << table;
  // A local time "YYYY-MM-DD HH:MM:SS", not Unix ms.
  EXPECT_TRUE(std::regex_search(second, std::regex(R"(\d{4}-\d{2}-\d{2} \d{2}:\d{2}:\d{2})")))
      << second;

  const CliRun csv = Cli("result " + job + " --format csv");
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  const json result = json::parse(Cli("result " + job).out);
  std::istringstream rows(csv.out);
  std::string line;
  std::getline(rows, line);
  EXPECT_EQ(line, "t,q1,q2,qd1,qd2,qdd1,qdd2,theta1,theta2,tau1,tau2");
  std::size_t k = 0;
  while (std::getline(rows, line)) {
    std::vector<double> cells;
    std::stringstream cell(line);
    std::string value;
    while (std::getline(cell, value, ',')) cells.push_back(std::stod(value));
    ASSERT_EQ(cells.size(), 11u) << line;
    EXPECT_EQ(cells[0], result["trajectory"]["t"][k].get<double>());
    EXPECT_EQ(cells[2], result["trajectory"]["q"][1][k].get<double>());
    EXPECT_EQ(cells[8], result["trajectory"]["theta"][1][k].get<double>());
    ++k;
  }
  EXPECT_EQ(k, result["trajectory"]["t"].size());

  const CliRun rigid = Cli("dispatch " + job + " --driver arm-1 --springs rigid --wait");
  ASSERT_EQ(rigid.exit_code, 0) << rigid.err;
  const json execution = json::parse(rigid.out);
  EXPECT_EQ(execution["springs"]["set"], "rigid");
  const std::string eid = execution["id"];
  const CliRun summary = Cli("execution " + eid + " --format summary");
  ASSERT_EQ(summary.exit_code, 0) << summary.err;
  EXPECT_NE(summary.out.find("springs: rigid"), std::string::npos) << summary.out;
  // The J1 row: "  J1  MEASURED  PREDICTED  DIFF %", the figures those of the document.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary.out, m, std::regex(R"(J1\s+(\S+)\s+(\S+)\s+(\S+) %)")))
      << summary.out;
  EXPECT_NEAR(std::stod(m[1]), execution["report"]["measured"]["J1"].get<double>(),
              1e-5 * execution["report"]["measured"]["J1"].get<double>());
  EXPECT_NEAR(std::stod(m[2]), execution["report"]["predicted"]["J1"].get<double>(),
              1e-5 * execution["report"]["predicted"]["J1"].get<double>());
  const CliRun list = Cli("executions " + job + " --format summary");
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("springs: rigid"), std::string::npos) << list.out;

  const CliRun telemetry = Cli("telemetry " + eid + " --csv");
  ASSERT_EQ(telemetry.exit_code, 0) << telemetry.err;
  std::istringstream telemetry_lines(telemetry.out);
  std::getline(telemetry_lines, line);
  EXPECT_EQ(line,
            "t,q1,q2,theta1,theta2,current1,current2,q_d1,q_d2,theta_d1,theta_d2,tau_d1,tau_d2,"
            "tau1,tau2");

  const CliRun task = Cli("task " + job);
  ASSERT_EQ(task.exit_code, 0) << task.err;
  EXPECT_EQ(task.out, Read(ExamplePath("table2_sea_j1.json")));
}

}  // namespace
}  // namespace springtune
