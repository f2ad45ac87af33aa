// Every way POST /v1/jobs/{id}/dispatch is refused, through the pure router over a real SQLite
// store and a real driver hub: the body (read by proto's ReadDispatchRequest), the job, and the
// hub's outcomes (DispatchResult), each with the status of the error table, its code and path.
// The statuses, codes and paths are those the router gave before the table (issue 19).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/server/driver_hub.hpp"
#include "springtune/server/router.hpp"
#include "test_driver.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;
using test_support::SilentLink;
using test_support::TwoJointHello;
namespace driver = proto::driver;

std::string Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class RouterDispatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-dispatch-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = OpenSqliteJobStore(dir_ + "/jobs.db");
    task_ = Example("table2_sea_j1.json");
    const auto parsed = proto::ParseTask(task_);
    ASSERT_TRUE(parsed.ok());
    const auto solved = proto::SolveTask(*parsed.task, nullptr);
    ASSERT_TRUE(solved.result);
    done_ = Finished(solved.result->dump());
    hub_ = std::make_unique<DriverHub>(*store_, DriverHubOptions{});
    RouterConfig config;
    config.drivers = hub_.get();
    router_ = std::make_unique<Router>(*store_, config);
  }
  void TearDown() override {
    router_.reset();
    hub_.reset();
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  // A succeeded job of the task with this result document.
  std::string Finished(const std::string& result) {
    const std::string id = store_->Submit(task_, "", {}).job.id;
    store_->ClaimNext();
    store_->Finish(id, JobState::kSucceeded, result, "", {});
    return id;
  }
  HttpResponse Dispatch(const std::string& job, const std::string& body) {
    return router_->Route(HttpRequest{"POST", "/v1/jobs/" + job + "/dispatch", {}, body});
  }

  std::string dir_, task_, done_;
  std::unique_ptr<JobStore> store_;
  std::unique_ptr<DriverHub> hub_;
  std::unique_ptr<Router> router_;
};

struct Refusal {
  std::string body;
  int status;
  std::string code;
  std::string path;  // "" for none
};

void ExpectRefused(const HttpResponse& r, const Refusal& want) {
  SCOPED_TRACE(want.body);
  EXPECT_EQ(r.status, want.status) << r.Body();
  const json doc = json::parse(r.Body(), nullptr, false);
  ASSERT_TRUE(doc.is_object()) << r.Body();
  const json& error = doc["error"];
  EXPECT_EQ(error["code"], want.code) << r.Body();
  if (want.path.empty()) {
    EXPECT_FALSE(error.contains("path")) << r.Body();
  } else {
    EXPECT_EQ(error.value("path", ""), want.path) << r.Body();
  }
  EXPECT_FALSE(error.value("message", "").empty());
}

TEST_F(RouterDispatchTest, ABadBodyIs400WithItsCodeAndPath) {
  const std::string max = std::to_string(driver::kMaxCycles);
  const std::vector<Refusal> refusals = {
      {"not json", 400, "parse_error", ""},
      {"", 400, "parse_error", ""},
      {"[1, 2]", 400, "parse_error", ""},
      {R"({"driver": "arm-1", "cylces": 2})", 400, "unknown_field", "/cylces"},
      {R"({"driver": "arm-1", "a/b": 2})", 400, "unknown_field", "/a~1b"},
      {R"({})", 400, "missing_field", "/driver"},
      {R"({"cycles": 2})", 400, "missing_field", "/driver"},
      {R"({"driver": 3})", 400, "type_error", "/driver"},
      {R"({"driver": ""})", 400, "type_error", "/driver"},
      {R"({"driver": null})", 400, "type_error", "/driver"},
      {R"({"driver": "arm-1", "cycles": 0})", 400, "invalid_value", "/cycles"},
      {R"({"driver": "arm-1", "cycles": -3})", 400, "invalid_value", "/cycles"},
      {R"({"driver": "arm-1", "cycles": )" + std::to_string(driver::kMaxCycles + 1) + "}", 400,
       "invalid_value", "/cycles"},
      {R"({"driver": "arm-1", "cycles": 2.5})", 400, "type_error", "/cycles"},
      {R"({"driver": "arm-1", "cycles": "2"})", 400, "type_error", "/cycles"},
      {R"({"driver": "arm-1", "springs": "softest"})", 400, "invalid_value", "/springs"},
      {R"({"driver": "arm-1", "springs": 7})", 400, "type_error", "/springs"},
      {R"({"driver": "arm-1", "springs": [-1.0, 0.1]})", 400, "invalid_value", "/springs/0"},
  };
  for (const Refusal& refusal : refusals) ExpectRefused(Dispatch(done_, refusal.body), refusal);
  // The body is read before the job is looked up: a bad body of an unknown job is still 400.
  ExpectRefused(Dispatch("nosuchjob", "{}"),
                {"{} of an unknown job", 400, "missing_field", "/driver"});
  // The bound itself is a valid body (then the driver is unknown).
  ExpectRefused(Dispatch(done_, R"({"driver": "arm-1", "cycles": )" + max + "}"),
                {"cycles at the bound", 404, "not_found", ""});
  ExpectRefused(Dispatch(done_, R"({"driver": "arm-1", "cycles": 2.0})"),
                {"cycles 2.0", 404, "not_found", ""});
}

TEST_F(RouterDispatchTest, TheJobAndTheHubsOutcomesHaveTheirStatuses) {
  const std::string body = R"({"driver": "arm-1", "cycles": 1})";
  ExpectRefused(Dispatch("nosuchjob", body), {"unknown job", 404, "not_found", ""});
  ExpectRefused(Dispatch(Finished("{}"), body), {"no trajectory", 409, "not_dispatchable", ""});
  const std::string queued = store_->Submit(task_, "", {}).job.id;
  ExpectRefused(Dispatch(queued, body), {"queued job", 409, "conflict", ""});
  ExpectRefused(Dispatch(done_, body), {"no driver", 404, "not_found", ""});

  auto link = std::make_shared<SilentLink>();
  ASSERT_FALSE(hub_->Register(TwoJointHello("arm-1"), link));
  // One spring for a two-joint job: the springs reader's error, at /springs.
  const HttpResponse one_spring = Dispatch(done_, R"({"driver": "arm-1", "springs": [0.1]})");
  EXPECT_EQ(one_spring.status, 400) << one_spring.Body();
  const json error = json::parse(one_spring.Body())["error"];
  EXPECT_EQ(error.value("path", "").rfind("/springs", 0), 0u) << one_spring.Body();
  EXPECT_TRUE(ErrorCodeNamed(error["code"].get<std::string>()).has_value());

  const HttpResponse sent = Dispatch(done_, body);
  ASSERT_EQ(sent.status, 202) << sent.Body();
  EXPECT_EQ(json::parse(sent.Body())["status"], "dispatched");
  ExpectRefused(Dispatch(done_, body), {"busy driver", 409, "busy", ""});

  // An arm that announced another robot (its first link twice as long).
  json robot = json::parse(task_)["robot"];
  robot["links"][0]["length"] = robot["links"][0]["length"].get<double>() * 2.0;
  driver::Hello other = TwoJointHello("arm-2");
  other.model = {{"robot", robot}};
  ASSERT_FALSE(hub_->Register(other, std::make_shared<SilentLink>()));
  const HttpResponse model = Dispatch(done_, R"({"driver": "arm-2"})");
  ExpectRefused(model, {"another robot", 409, "model", ""});
  EXPECT_NE(json::parse(model.Body())["error"]["message"].get<std::string>().find("length"),
            std::string::npos)
      << model.Body();
}

TEST_F(RouterDispatchTest, ADaemonWithoutDriversIs503) {
  Router no_drivers(*store_, {});
  ExpectRefused(no_drivers.Route(HttpRequest{
                    "POST", "/v1/jobs/" + done_ + "/dispatch", {}, R"({"driver": "arm-1"})"}),
                {"no hub", 503, "unavailable", ""});
}

}  // namespace
}  // namespace springtune::server
