// springtune-worker, the real binary over pipes: results equal the in-process solve, invalid
// tasks fail with their error, optimisations report progress and stop on cancel; the progress
// and succeeded lines read as text by the daemon (worker_protocol.hpp) carry what they must.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "worker_protocol.hpp"

namespace {

using nlohmann::json;

json Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

// The worker with its stdin and stdout on pipes.
class Worker {
 public:
  Worker() {
    int in[2], out[2];
    EXPECT_EQ(pipe(in), 0);
    EXPECT_EQ(pipe(out), 0);
    pid_ = fork();
    if (pid_ == 0) {
      dup2(in[0], 0);
      dup2(out[1], 1);
      close(in[1]);
      close(out[0]);
      execl(SPRINGTUNE_WORKER, SPRINGTUNE_WORKER, static_cast<char*>(nullptr));
      _exit(127);
    }
    close(in[0]);
    close(out[1]);
    to_ = fdopen(in[1], "w");
    from_ = fdopen(out[0], "r");
  }
  ~Worker() {
    if (to_) fclose(to_);
    if (from_) fclose(from_);
    int status = 0;
    waitpid(pid_, &status, 0);
  }

  void Send(const json& line) {
    const std::string text = line.dump() + "\n";
    fwrite(text.data(), 1, text.size(), to_);
    fflush(to_);
  }
  void CloseInput() {
    fclose(to_);
    to_ = nullptr;
  }
  json Receive() {
    std::string line;
    int c;
    while ((c = fgetc(from_)) != EOF && c != '\n') line.push_back(static_cast<char>(c));
    if (line.empty()) ADD_FAILURE() << "the worker's line was empty (or it closed its output)";
    last_line_ = line;
    return line.empty() ? json() : json::parse(line);
  }
  // The text of the line Receive read last.
  const std::string& last_line() const { return last_line_; }
  // The first line that is not a progress event of the job.
  json Final(int* progress = nullptr) {
    while (true) {
      json msg = Receive();
      if (msg.is_null() || msg.value("event", "") != "progress") return msg;
      if (progress) ++*progress;
    }
  }
  int ExitStatus() {
    CloseInput();
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
  FILE* to_ = nullptr;
  FILE* from_ = nullptr;
  std::string last_line_;
};

// The result without its timings.
json Stable(json result) {
  result["solver"].erase("time_ms");
  result["solver"].erase("optimizer_time_ms");
  return result;
}

TEST(Worker, ResultsEqualTheInProcessSolve) {
  Worker worker;
  for (const char* name : {"table2_sea_j1.json", "pea_vertical.json", "samples_measured.json",
                           "table3_sea_j2_optimize.json"}) {
    const json task = Example(name);
    worker.Send({{"job", name}, {"task", task}});
    const json reply = worker.Final();
    ASSERT_EQ(reply.value("event", ""), "succeeded") << name << ": " << reply.dump();
    EXPECT_EQ(reply["job"], name);
    const auto parsed = springtune::proto::ParseTaskJson(task);
    ASSERT_TRUE(parsed.ok());
    const auto local = springtune::proto::SolveTask(*parsed.task);
    ASSERT_TRUE(local.result);
    EXPECT_EQ(Stable(reply["result"]), Stable(*local.result)) << name;
    // As the daemon reads it: the result's text, and its list fields beside it.
    const auto text = springtune::server::JobLineReader(name).Succeeded(worker.last_line());
    ASSERT_TRUE(text) << name;
    EXPECT_EQ(json::parse(text->result), reply["result"]) << name;
    const auto list = springtune::proto::ListFieldsOf(*local.result);
    EXPECT_EQ(text->list.savings_vs_rigid, list.savings_vs_rigid) << name;
    EXPECT_EQ(text->list.stiffness, list.stiffness) << name;
    EXPECT_FALSE(text->list.stiffness.empty()) << name;
    EXPECT_FALSE(springtune::server::JobLineReader("another job").Succeeded(worker.last_line()));
  }
  EXPECT_EQ(worker.ExitStatus(), 0);
}

TEST(Worker, AnInvalidTaskFailsWithItsErrorAndTheWorkerGoesOn) {
  Worker worker;
  json task = Example("table2_sea_j2.json");
  task["robot"]["links"][1]["mass"] = -0.2;
  worker.Send({{"job", "bad"}, {"task", task}});
  worker.Send(json::parse(R"({"nonsense": true})"));
  worker.Send({{"job", "good"}, {"task", Example("table2_sea_j2.json")}});
  // The protocol error is answered by the reader at once, so it may come before the job's.
  json failed, protocol, succeeded;
  for (int i = 0; i < 3; ++i) {
    const json msg = worker.Final();
    const std::string event = msg.value("event", "");
    (event == "failed" ? failed : event == "protocol_error" ? protocol : succeeded) = msg;
  }
  EXPECT_EQ(failed["job"], "bad");
  EXPECT_EQ(failed["error"]["code"], "invalid_value");
  EXPECT_EQ(failed["error"]["path"], "/robot/links/1/mass");
  EXPECT_EQ(protocol["error"]["code"], "invalid_value");
  EXPECT_EQ(succeeded["event"], "succeeded");
  EXPECT_EQ(succeeded["job"], "good");
}

TEST(Worker, AnOptimisationReportsProgressAndStopsOnCancel) {
  Worker worker;
  int progress = 0;
  worker.Send({{"job", "t3"}, {"task", Example("table3_sea_j2_optimize.json")}});
  EXPECT_EQ(worker.Final(&progress)["event"], "succeeded");
  EXPECT_GT(progress, 5);

  worker.Send({{"job", "long"}, {"task", Example("table3_torque_limited_optimize.json")}});
  const json first = worker.Receive();
  ASSERT_EQ(first.value("event", ""), "progress") << first.dump();
  // As the daemon reads it: the object its event streams send.
  const auto text = springtune::server::JobLineReader("long").Progress(worker.last_line());
  ASSERT_TRUE(text) << worker.last_line();
  const json reported = json::parse(*text);
  for (const char* member : {"harmonics", "iteration", "objective", "infeasibility"}) {
    EXPECT_TRUE(reported[member].is_number()) << member << " in " << *text;
  }
  const auto asked = std::chrono::steady_clock::now();
  worker.Send({{"cancel", "long"}});
  const json reply = worker.Final();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - asked).count();
  EXPECT_EQ(reply["event"], "cancelled");
  EXPECT_EQ(reply["job"], "long");
  EXPECT_LT(seconds, 1.0);
}

}  // namespace
