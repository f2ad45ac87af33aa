// What the dashboard (issue 6) asks of the router, without sockets: its files at / and /assets/
// (no token, ETag and 304, a 404 that says how to get them), GET /v1/whoami, the all-jobs
// event stream GET /v1/events, and the job list's summaries; and of JobEvents, that the
// all-jobs listener hears every job's states but not their iterations.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "springtune/server/job_events.hpp"
#include "springtune/server/router.hpp"
#include "springtune/server/static_assets.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

std::string Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void Write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

std::map<std::string, std::string> As(const std::string& token) {
  return {{"authorization", "Bearer " + token}};
}

class RouterDashboardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-router-dashboard-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = OpenSqliteJobStore(dir_ + "/jobs.db");
    Write(dir_ + "/ui/index.html", "<!doctype html><title>springtune</title>");
    Write(dir_ + "/ui/assets/app.js", "export const x = 1;\n");
    Write(dir_ + "/ui/assets/style.css", "body { margin: 0 }\n");
  }
  void TearDown() override {
    store_.reset();
    fs::remove_all(dir_);
  }
  static HttpRequest Request(std::string method, std::string target,
                             std::map<std::string, std::string> headers = {},
                             std::string body = "") {
    return HttpRequest{std::move(method), std::move(target), std::move(headers), std::move(body)};
  }
  static std::string HeaderOf(const HttpResponse& r, const std::string& name) {
    for (const auto& [key, value] : r.headers) {
      if (key == name) return value;
    }
    return "";
  }

  std::string dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(RouterDashboardTest, TheFilesAreServedWithoutATokenWithTheirTypesAndETags) {
  std::string error;
  const auto assets = StaticAssets::Load(dir_ + "/ui", &error);
  ASSERT_TRUE(assets) << error;
  EXPECT_EQ(assets->files(), 3u);
  RouterConfig config;
  config.tokens = TokenTable::Parse("r0 read\n", &error);
  config.dashboard = &*assets;
  Router router(*store_, config);

  const HttpResponse page = router.Route(Request("GET", "/"));
  ASSERT_EQ(page.status, 200) << page.Body();
  EXPECT_EQ(page.content_type, "text/html; charset=utf-8");
  EXPECT_EQ(page.Body(), "<!doctype html><title>springtune</title>");
  EXPECT_NE(HeaderOf(page, "Content-Security-Policy").find("default-src 'self'"),
            std::string::npos);
  EXPECT_EQ(router.Route(Request("GET", "/index.html")).Body(), page.Body());

  const HttpResponse script = router.Route(Request("GET", "/assets/app.js"));
  ASSERT_EQ(script.status, 200);
  EXPECT_EQ(script.content_type, "text/javascript; charset=utf-8");
  EXPECT_EQ(script.Body(), "export const x = 1;\n");
  EXPECT_EQ(router.Route(Request("GET", "/assets/style.css")).content_type,
            "text/css; charset=utf-8");

  // A browser's revalidation: the same ETag is 304 with no body; another is the file again.
  const std::string etag = HeaderOf(script, "ETag");
  ASSERT_FALSE(etag.empty());
  const HttpResponse same =
      router.Route(Request("GET", "/assets/app.js", {{"if-none-match", etag}}));
  EXPECT_EQ(same.status, 304);
  EXPECT_TRUE(same.Body().empty());
  EXPECT_EQ(router.Route(Request("GET", "/assets/app.js", {{"if-none-match", "\"old\""}})).status,
            200);
  EXPECT_NE(HeaderOf(page, "ETag"), etag);

  EXPECT_EQ(router.Route(Request("GET", "/assets/missing.js")).status, 404);
  EXPECT_EQ(router.Route(Request("GET", "/assets/../jobs.db")).status, 404);
  EXPECT_EQ(router.Route(Request("POST", "/")).status, 405);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs")).status, 401);  // the data still need one
}

TEST_F(RouterDashboardTest, WithoutADashboardTheRootSaysHowToGetOne) {
  Router router(*store_, {});
  const HttpResponse r = router.Route(Request("GET", "/"));
  EXPECT_EQ(r.status, 404);
  EXPECT_NE(json::parse(r.Body())["error"]["message"].get<std::string>().find("--dashboard"),
            std::string::npos);
}

TEST_F(RouterDashboardTest, LoadingRefusesWhatCannotBeADashboard) {
  std::string error;
  EXPECT_FALSE(StaticAssets::Load(dir_ + "/nowhere", &error));
  EXPECT_NE(error.find("not a folder"), std::string::npos) << error;
  Write(dir_ + "/bare/assets/app.js", "1");
  EXPECT_FALSE(StaticAssets::Load(dir_ + "/bare", &error));
  EXPECT_NE(error.find("index.html"), std::string::npos) << error;
  EXPECT_FALSE(StaticAssets::Load(dir_ + "/ui", &error, 10));
  EXPECT_NE(error.find("more than 10 bytes"), std::string::npos) << error;
  EXPECT_EQ(ContentTypeOf("uPlot.esm.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(ContentTypeOf("index.json"), "application/json");
  EXPECT_EQ(ContentTypeOf("blob.bin"), "application/octet-stream");
}

TEST_F(RouterDashboardTest, WhoAmITellsTheTokensRoles) {
  const json open = json::parse(Router(*store_, {}).Route(Request("GET", "/v1/whoami")).Body());
  EXPECT_EQ(open, json::parse(R"({"auth": false, "roles": ["admin"]})"));

  std::string error;
  RouterConfig config;
  config.tokens = TokenTable::Parse("r0 read\nd0 driver\nlab submit,read\n", &error);
  Router router(*store_, config);
  EXPECT_EQ(router.Route(Request("GET", "/v1/whoami")).status, 401);
  EXPECT_EQ(router.Route(Request("GET", "/v1/whoami", As("wrong"))).status, 401);
  EXPECT_EQ(json::parse(router.Route(Request("GET", "/v1/whoami", As("r0"))).Body())["roles"],
            json::parse(R"(["read"])"));
  // A driver-only token may ask too (it could not GET anything else).
  EXPECT_EQ(json::parse(router.Route(Request("GET", "/v1/whoami", As("d0"))).Body())["roles"],
            json::parse(R"(["driver"])"));
  const json lab = json::parse(router.Route(Request("GET", "/v1/whoami", As("lab"))).Body());
  EXPECT_EQ(lab["auth"], true);
  EXPECT_EQ(lab["roles"].size(), 2u);
  EXPECT_EQ(router.Route(Request("POST", "/v1/whoami", As("lab"))).status, 405);
}

TEST_F(RouterDashboardTest, TheAllJobsStreamNeedsRead) {
  std::string error;
  RouterConfig config;
  config.tokens = TokenTable::Parse("r0 read\nd0 driver\n", &error);
  Router router(*store_, config);
  EXPECT_EQ(router.Route(Request("GET", "/v1/events")).status, 401);
  EXPECT_EQ(router.Route(Request("GET", "/v1/events", As("d0"))).status, 403);
  EXPECT_EQ(router.Route(Request("POST", "/v1/events", As("r0"))).status, 405);
  const HttpResponse r = router.Route(Request("GET", "/v1/events", As("r0")));
  EXPECT_TRUE(r.stream_all);
  EXPECT_TRUE(r.stream_job.empty());
}

TEST_F(RouterDashboardTest, TheListCarriesEachJobsSummary) {
  Router router(*store_, {});
  auto submit = [&](const std::string& example) -> std::string {
    return json::parse(
        router.Route(Request("POST", "/v1/jobs", {}, Example(example))).Body())["id"];
  };
  const std::string fourier = submit("table2_sea_j2.json");
  const std::string optimize = submit("table3_sea_j2_optimize.json");
  const std::string pea = submit("pea_vertical.json");
  ASSERT_EQ(store_->ClaimNext()->id, fourier);
  store_->Finish(fourier, JobState::kSucceeded,
                 R"({"stiffness": [0.157, null], "savings_vs_rigid": 0.54})", "",
                 {0.54, "[0.157,null]"});

  const json list = json::parse(router.Route(Request("GET", "/v1/jobs")).Body())["jobs"];
  ASSERT_EQ(list.size(), 3u);
  const json& p = list[0];
  const json& o = list[1];
  const json& f = list[2];
  EXPECT_EQ(p["id"], pea);
  EXPECT_EQ(p["actuator"], "pea");
  EXPECT_EQ(p["trajectory"], "fourier");
  EXPECT_EQ(o["id"], optimize);
  EXPECT_EQ(o["trajectory"], "optimize");
  EXPECT_EQ(o["index"], "J2");
  EXPECT_EQ(o["status"], "queued");
  EXPECT_TRUE(o["savings_vs_rigid"].is_null());
  EXPECT_TRUE(o["stiffness"].is_null());
  EXPECT_EQ(o["name"], json::parse(Example("table3_sea_j2_optimize.json"))["name"]);
  EXPECT_EQ(f["status"], "succeeded");
  EXPECT_EQ(f["savings_vs_rigid"], 0.54);
  EXPECT_EQ(f["stiffness"], json::parse("[0.157, null]"));
  EXPECT_EQ(f["actuator"], "sea");
  EXPECT_TRUE(f.contains("started_ms"));
  EXPECT_TRUE(f.contains("finished_ms"));
  EXPECT_FALSE(o.contains("started_ms"));
}

TEST(JobEventsTest, ALateSubscriberOfARunningJobHearsItsIterationsSoFarOnce) {
  JobEvents events;
  events.Publish("a", "progress", R"({"iteration":0})");  // not running yet: not kept
  events.Publish("a", "state", R"({"id":"a","status":"running"})");
  events.Publish("a", "progress", R"({"iteration":1})");
  events.Publish("a", "progress", R"({"iteration":2})");
  std::vector<std::string> heard;
  auto late = events.Subscribe("a", [&](const std::string& event, const std::string& data) {
    heard.push_back(event + " " + data);
  });
  events.Publish("a", "progress", R"({"iteration":3})");
  EXPECT_EQ(heard,
            (std::vector<std::string>{R"(progress {"iteration":1})", R"(progress {"iteration":2})",
                                      R"(progress {"iteration":3})"}));
  events.Publish("a", "state", R"({"id":"a","status":"succeeded"})");
  std::size_t after = 0;
  auto later = events.Subscribe("a", [&](const std::string&, const std::string&) { ++after; });
  EXPECT_EQ(after, 0u);  // finished: nothing kept
}

TEST(JobEventsTest, TheAllJobsListenerHearsEveryJobsStatesButNotItsIterations) {
  JobEvents events;
  std::vector<std::string> all, one;
  auto a =
      events.Subscribe(JobEvents::kAllJobs, [&](const std::string& event, const std::string& data) {
        all.push_back(event + " " + data);
      });
  auto b = events.Subscribe("j1", [&](const std::string& event, const std::string& data) {
    one.push_back(event + " " + data);
  });
  const std::string q1 = JobEvents::StateData("j1", "queued");
  const std::string r1 = JobEvents::StateData("j1", "running");
  const std::string q2 = JobEvents::StateData("j2", "queued");
  events.Publish("j1", "state", q1);
  events.Publish("j1", "state", r1);
  events.Publish("j1", "progress", "it 1");
  events.Publish("j2", "state", q2);
  EXPECT_EQ(all, (std::vector<std::string>{"state " + q1, "state " + r1, "state " + q2}));
  EXPECT_EQ(one, (std::vector<std::string>{"state " + q1, "state " + r1, "progress it 1"}));
  a.reset();
  events.Publish("j3", "state", JobEvents::StateData("j3", "queued"));
  EXPECT_EQ(all.size(), 3u);
  EXPECT_EQ(events.Subscribers(), 1u);
}

// The submit's `queued` goes out after the store's commit, when a worker may have claimed the
// job already (bench_daemon (e) saw it once in 60 jobs): the streams still hear queued first.
TEST(JobEventsTest, AJobsStatesGoOutInTheOrderTheyHappened) {
  JobEvents events;
  std::vector<std::string> all;
  auto a =
      events.Subscribe(JobEvents::kAllJobs, [&](const std::string& event, const std::string& data) {
        all.push_back(event + " " + data);
      });
  const std::string queued = JobEvents::StateData("j", "queued");
  const std::string running = JobEvents::StateData("j", "running");
  const std::string done = JobEvents::StateData("j", "succeeded");
  events.Publish("j", "state", running);  // claimed before the submit's hook ran
  events.Publish("j", "state", queued);   // the hook, late: already announced
  events.Publish("j", "state", done);
  EXPECT_EQ(all,
            (std::vector<std::string>{"state " + queued, "state " + running, "state " + done}));
  events.Publish("j", "state", queued);  // later still: dropped as well
  EXPECT_EQ(all.size(), 3u);
  // A job first heard of cancelled (through another daemon) was queued before, too.
  events.Publish("k", "state", JobEvents::StateData("k", "cancelled"));
  EXPECT_EQ(all.size(), 5u);
  EXPECT_EQ(all[3], "state " + JobEvents::StateData("k", "queued"));
}

}  // namespace
}  // namespace springtune::server
