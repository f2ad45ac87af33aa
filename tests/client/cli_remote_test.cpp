// The daemon commands of the CLI (remote_commands.hpp) run in-process against the loopback test
// server: what goes to standard output and standard error, and the exit codes of the usage text.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "remote_commands.hpp"
#include "test_server.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;
using testing::CannedResponse;
using testing::EventStream;
using testing::JsonResponse;
using testing::RecordedRequest;
using testing::TestServer;

const json kResult = {{"stiffness", {0.21, 0.09}}, {"savings_vs_rigid", 0.62}};

struct CliRun {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// `springtune ARGS --server URL` with `stdin_text` on standard input; stderr is no terminal.
CliRun Springtune(std::vector<std::string> args, const std::string& server,
                  const std::string& stdin_text = "") {
  args.emplace_back("--server");
  args.push_back(server);
  std::string why;
  const auto parsed = ParseRemoteArgs(args, "", "", &why);
  EXPECT_TRUE(parsed) << why;
  if (!parsed) return {};
  std::FILE* input = std::tmpfile();
  std::fputs(stdin_text.c_str(), input);
  std::rewind(input);
  std::ostringstream out;
  std::ostringstream err;
  CliRun run;
  run.exit_code = RunRemote(*parsed, RemoteIo{input, out, err, false, 80});
  std::fclose(input);
  run.out = out.str();
  run.err = err.str();
  return run;
}

json ErrorOf(const CliRun& run) {
  const json doc = json::parse(run.err.substr(run.err.find("{\n  \"error\"")), nullptr, false);
  EXPECT_TRUE(doc.is_object() && doc.contains("error")) << run.err;
  return doc.is_object() && doc.contains("error") ? doc["error"] : json();
}

// A daemon with one job, j1, that runs and ends as `final` (with `error` when failed).
TestServer::Handler Daemon(const std::string& final, const json& error = nullptr) {
  return [final, error](const RecordedRequest& r) {
    if (r.method == "POST") {
      if (r.body.find("J4") != std::string::npos) {
        return JsonResponse(400, {{"error",
                                   {{"code", "invalid_value"},
                                    {"message", "/index: expected J1, J2 or JT, got \"J4\""},
                                    {"path", "/index"}}}});
      }
      return JsonResponse(202, {{"id", "j1"}, {"status", "queued"}});
    }
    json state = {{"id", "j1"}, {"status", final}};
    if (!error.is_null()) state["error"] = error;
    if (r.target == "/v1/jobs/j1/events") {
      return EventStream(
          {"event: state\ndata: {\"id\": \"j1\", \"status\": \"queued\"}\n\n",
           "event: state\ndata: {\"id\": \"j1\", \"status\": \"running\"}\n\n"
           ": keep-alive\n\n",
           "event: progress\ndata: {\"harmonics\": 2, \"iteration\": 7, \"objective\": "
           "0.01234, \"infeasibility\": 0.0}\n\n",
           "event: state\ndata: " + state.dump() + "\n\n"});
    }
    if (r.target == "/v1/jobs/j1") {
      json doc = state;
      if (final == "succeeded") doc["result"] = kResult;
      return JsonResponse(200, doc);
    }
    CannedResponse unknown =
        JsonResponse(404, {{"error", {{"code", "not_found"}, {"message", "no job"}}}});
    unknown.headers = {{"X-Request-Id", "r-7"}};
    return unknown;
  };
}

TEST(ClientCli, SubmitPrintsIdAndStatus) {
  TestServer server(Daemon("succeeded"));
  const CliRun run = Springtune({"submit", "-", "--idempotency-key", "k1"}, server.url(), "{}");
  EXPECT_EQ(run.exit_code, kExitOk) << run.err;
  EXPECT_EQ(json::parse(run.out), json({{"id", "j1"}, {"status", "queued"}}));
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(server.requests().at(0).headers.at("idempotency-key"), "k1");
  EXPECT_EQ(server.requests().at(0).body, "{}");
}

TEST(ClientCli, SubmitWaitFollowsTheJobAndPrintsTheResult) {
  TestServer server(Daemon("succeeded"));
  const CliRun run = Springtune({"submit", "--wait", "-"}, server.url(), "{}");
  EXPECT_EQ(run.exit_code, kExitOk) << run.err;
  EXPECT_EQ(json::parse(run.out), kResult);
  EXPECT_EQ(run.err, "submitted job j1 to " + server.url() +
                         "\n"
                         "state queued\n"
                         "state running\n"
                         "harmonics 2 iteration 7 objective 1.234e-02 infeasibility 0.0e+00\n"
                         "state succeeded\n");
}

TEST(ClientCli, SubmitWaitOfAFailedJobIsItsErrorDocument) {
  TestServer server(Daemon("failed", {{"code", "worker_crashed"}, {"message", "signal 9"}}));
  const CliRun run = Springtune({"submit", "--wait", "-"}, server.url(), "{}");
  EXPECT_EQ(run.exit_code, kExitFailed);
  EXPECT_EQ(run.out, "");
  EXPECT_NE(run.err.find("state failed worker_crashed: signal 9\n"), std::string::npos) << run.err;
  EXPECT_EQ(ErrorOf(run), json({{"code", "worker_crashed"}, {"message", "signal 9"}}));
}

TEST(ClientCli, InfeasibleJobIsTheTasksFaultAsInSolve) {
  TestServer server(Daemon("failed", {{"code", "infeasible"},
                                      {"message", "waypoint 1 is out of reach"},
                                      {"path", "/trajectory/optimize/waypoints/1"}}));
  const CliRun run = Springtune({"submit", "--wait", "-"}, server.url(), "{}");
  EXPECT_EQ(run.exit_code, kExitInvalid);
  EXPECT_EQ(ErrorOf(run)["path"], "/trajectory/optimize/waypoints/1");
}

TEST(ClientCli, InvalidTaskExitsTwoWithTheServersErrorDocument) {
  TestServer server(Daemon("succeeded"));
  const CliRun run = Springtune({"submit", "-"}, server.url(), R"({"index": "J4"})");
  EXPECT_EQ(run.exit_code, kExitInvalid);
  EXPECT_EQ(run.out, "");
  EXPECT_EQ(ErrorOf(run), json({{"code", "invalid_value"},
                                {"message", "/index: expected J1, J2 or JT, got \"J4\""},
                                {"path", "/index"}}));
}

TEST(ClientCli, UnreadableTaskFileIsAnIoError) {
  TestServer server(Daemon("succeeded"));
  const CliRun run = Springtune({"submit", "/nonexistent/task.json"}, server.url());
  EXPECT_EQ(run.exit_code, kExitInvalid);
  EXPECT_EQ(ErrorOf(run)["code"], "io_error");
  EXPECT_TRUE(server.requests().empty());
}

TEST(ClientCli, ResultOfEachKindOfJob) {
  {
    TestServer server(Daemon("succeeded"));
    const CliRun run = Springtune({"result", "j1"}, server.url());
    EXPECT_EQ(run.exit_code, kExitOk) << run.err;
    EXPECT_EQ(json::parse(run.out), kResult);
  }
  {
    TestServer server(Daemon("running"));
    const CliRun run = Springtune({"result", "j1"}, server.url());
    EXPECT_EQ(run.exit_code, kExitNotFinished);
    EXPECT_EQ(run.out, "");
    EXPECT_EQ(ErrorOf(run)["code"], "not_finished");
  }
  {
    TestServer server(Daemon("cancelled"));
    const CliRun run = Springtune({"result", "j1"}, server.url());
    EXPECT_EQ(run.exit_code, kExitFailed);
    EXPECT_EQ(ErrorOf(run)["code"], "cancelled");
  }
  {
    TestServer server(Daemon("succeeded"));
    const CliRun run = Springtune({"result", "j9"}, server.url());
    EXPECT_EQ(run.exit_code, kExitFailed);
    EXPECT_EQ(ErrorOf(run),
              json({{"code", "not_found"}, {"message", "no job"}, {"request_id", "r-7"}}));
  }
}

TEST(ClientCli, StatusAndWatch) {
  TestServer server(Daemon("cancelled"));
  const CliRun status = Springtune({"status", "j1"}, server.url());
  EXPECT_EQ(status.exit_code, kExitOk) << status.err;
  EXPECT_EQ(json::parse(status.out)["status"], "cancelled");

  const CliRun watch = Springtune({"watch", "j1"}, server.url());
  EXPECT_EQ(watch.exit_code, kExitFailed);
  EXPECT_EQ(json::parse(watch.out), json({{"id", "j1"}, {"status", "cancelled"}}));
  EXPECT_NE(watch.err.find("state cancelled\n"), std::string::npos) << watch.err;
  EXPECT_EQ(ErrorOf(watch)["code"], "cancelled");
}

TEST(ClientCli, WatchTakesUpAStreamThatEndedEarly) {
  int watches = 0;
  TestServer server([&watches](const RecordedRequest&) {
    // The first stream ends while the job runs (a daemon restart, a proxy's idle cut).
    return ++watches == 1 ? EventStream({"event: state\ndata: {\"status\": \"running\"}\n\n"})
                          : EventStream({"event: state\ndata: {\"status\": \"succeeded\"}\n\n"});
  });
  const CliRun run = Springtune({"watch", "j1"}, server.url());
  EXPECT_EQ(run.exit_code, kExitOk) << run.err;
  EXPECT_EQ(json::parse(run.out), json({{"status", "succeeded"}}));
  EXPECT_EQ(run.err,
            "state running\n"
            "the event stream of job j1 ended before the job did; watching again\n"
            "state succeeded\n");
  EXPECT_EQ(watches, 2);
}

TEST(ClientCli, UnreachableDaemonIsAnErrorDocumentNamingIt) {
  const std::string url = "http://127.0.0.1:" + std::to_string(testing::UnusedPort());
  const CliRun run = Springtune({"health"}, url);
  EXPECT_EQ(run.exit_code, kExitFailed);
  EXPECT_EQ(ErrorOf(run), json({{"code", "unreachable"},
                                {"message", "cannot connect to " + url + ": Connection refused"}}));
}

TEST(ClientCli, BadServerUrlIsBadUsage) {
  const CliRun run = Springtune({"list"}, "https://daemon:8443");
  EXPECT_EQ(run.exit_code, kExitInvalid);
  EXPECT_EQ(ErrorOf(run)["code"], "bad_url");
}

}  // namespace
}  // namespace springtune::client
