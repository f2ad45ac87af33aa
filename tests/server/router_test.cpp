// The pure router over a real SQLite store: every call without sockets — submit (valid,
// invalid with its path, idempotent, queue full), get, list with paging, cancel, 404/405,
// and bearer tokens with roles (401, 403).
#include "springtune/server/router.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "route_pattern.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;

std::string Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class RouterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-router-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = OpenSqliteJobStore(dir_ + "/jobs.db");
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  static HttpRequest Request(std::string method, std::string target, std::string body = "",
                             std::map<std::string, std::string> headers = {}) {
    return HttpRequest{std::move(method), std::move(target), std::move(headers), std::move(body)};
  }

  std::string dir_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(RouterTest, SubmitThenGetThenCancel) {
  Router router(*store_, {});
  const HttpResponse submitted =
      router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json")));
  ASSERT_EQ(submitted.status, 202) << submitted.Body();
  const json s = json::parse(submitted.Body());
  EXPECT_EQ(s["status"], "queued");
  const std::string id = s["id"];
  const HttpResponse got = router.Route(Request("GET", "/v1/jobs/" + id));
  ASSERT_EQ(got.status, 200);
  const json g = json::parse(got.Body());
  EXPECT_EQ(g["id"], id);
  EXPECT_EQ(g["status"], "queued");
  EXPECT_TRUE(g["progress"].is_object());
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id)).status, 200);
  EXPECT_EQ(json::parse(router.Route(Request("GET", "/v1/jobs/" + id)).Body())["status"],
            "cancelled");
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id)).status, 409);
}

TEST_F(RouterTest, AFinishedJobCarriesItsResultOrError) {
  Router router(*store_, {});
  const std::string a = json::parse(
      router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j2.json"))).Body())["id"];
  const std::string b = json::parse(
      router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j2.json"))).Body())["id"];
  store_->ClaimNext();
  store_->Finish(a, JobState::kSucceeded, R"({"stiffness": [0.1, 0.2]})", "",
                 {std::nullopt, "[0.1,0.2]"});
  store_->ClaimNext();
  store_->Finish(b, JobState::kFailed, "",
                 R"({"error": {"code": "solver_failed", "message": "x"}})", {});
  const json ja = json::parse(router.Route(Request("GET", "/v1/jobs/" + a)).Body());
  EXPECT_EQ(ja["status"], "succeeded");
  EXPECT_EQ(ja["result"]["stiffness"][1], 0.2);
  const json jb = json::parse(router.Route(Request("GET", "/v1/jobs/" + b)).Body());
  EXPECT_EQ(jb["status"], "failed");
  EXPECT_EQ(jb["error"]["code"], "solver_failed");
}

TEST_F(RouterTest, AnInvalidTaskIs400WithItsPathAndNothingIsStored) {
  Router router(*store_, {});
  json task = json::parse(Example("table2_sea_j1.json"));
  task["robot"]["links"][0]["lenght"] = 0.1;
  const HttpResponse r = router.Route(Request("POST", "/v1/jobs", task.dump()));
  EXPECT_EQ(r.status, 400);
  const json e = json::parse(r.Body());
  EXPECT_EQ(e["error"]["code"], "unknown_field");
  EXPECT_EQ(e["error"]["path"], "/robot/links/0/lenght");
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", "{not json")).status, 400);
  EXPECT_EQ(store_->Count(JobState::kQueued), 0);
}

TEST_F(RouterTest, AnIdempotencyKeyReturnsTheSameJob) {
  Router router(*store_, {});
  const auto post = [&] {
    return json::parse(router
                           .Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json"),
                                          {{"idempotency-key", "k1"}}))
                           .Body())["id"];
  };
  EXPECT_EQ(post(), post());
  EXPECT_EQ(store_->Count(JobState::kQueued), 1);
}

// Issue 18 item 2: a fresh key used to skip the queue check (10 of 10 accepted at a cap of 2).
TEST_F(RouterTest, FreshIdempotencyKeysDoNotBypassTheQueueCapButARetryStillFindsItsJob) {
  RouterConfig config;
  config.max_queued = 2;
  Router router(*store_, config);
  const std::string task = Example("table2_sea_j1.json");
  int accepted = 0;
  int full = 0;
  std::string first;
  for (int i = 0; i < 10; ++i) {
    const HttpResponse r = router.Route(
        Request("POST", "/v1/jobs", task, {{"idempotency-key", "k" + std::to_string(i)}}));
    if (r.status == 202) ++accepted;
    if (r.status == 429) ++full;
    if (i == 0) first = json::parse(r.body)["id"];
  }
  EXPECT_EQ(accepted, 2);
  EXPECT_EQ(full, 8);
  EXPECT_EQ(store_->Count(JobState::kQueued), 2);
  const HttpResponse retry =
      router.Route(Request("POST", "/v1/jobs", task, {{"idempotency-key", "k0"}}));
  EXPECT_EQ(retry.status, 202) << retry.body;
  EXPECT_EQ(json::parse(retry.body)["id"], first);
}

TEST_F(RouterTest, TheSameIdempotencyKeyWithAnotherTaskIs422) {
  Router router(*store_, {});
  const HttpResponse a = router.Route(
      Request("POST", "/v1/jobs", Example("table2_sea_j1.json"), {{"idempotency-key", "k1"}}));
  ASSERT_EQ(a.status, 202);
  const HttpResponse b = router.Route(
      Request("POST", "/v1/jobs", Example("table2_sea_j2.json"), {{"idempotency-key", "k1"}}));
  EXPECT_EQ(b.status, 422) << b.body;
  EXPECT_EQ(json::parse(b.body)["error"]["code"], "idempotency_key_reused");
  EXPECT_EQ(store_->Count(JobState::kQueued), 1);
}

TEST_F(RouterTest, AFullQueueIs429WithRetryAfter) {
  RouterConfig config;
  config.max_queued = 2;
  Router router(*store_, config);
  const std::string task = Example("table2_sea_j1.json");
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", task)).status, 202);
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", task)).status, 202);
  const HttpResponse full = router.Route(Request("POST", "/v1/jobs", task));
  EXPECT_EQ(full.status, 429);
  EXPECT_EQ(json::parse(full.Body())["error"]["code"], "queue_full");
  bool retry_after = false;
  for (const auto& [name, value] : full.headers)
    retry_after |= name == "Retry-After" && value == "5";
  EXPECT_TRUE(retry_after);
}

TEST_F(RouterTest, ListIsNewestFirstAndPaged) {
  Router router(*store_, {});
  std::vector<std::string> ids;
  ids.reserve(5);
  for (int i = 0; i < 5; ++i) {
    ids.push_back(json::parse(
        router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json"))).Body())["id"]);
  }
  const json page = json::parse(router.Route(Request("GET", "/v1/jobs?limit=2")).Body());
  ASSERT_EQ(page["jobs"].size(), 2u);
  EXPECT_EQ(page["jobs"][0]["id"], ids[4]);
  const std::string next = page["next"];
  const json page2 =
      json::parse(router.Route(Request("GET", "/v1/jobs?limit=2&before=" + next)).Body());
  EXPECT_EQ(page2["jobs"][0]["id"], ids[2]);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs?limit=zero")).status, 400);
}

// The list is written as text (issue 17): what it says must be what a JSON printer would.
TEST_F(RouterTest, TheListIsTheJsonOfItsJobsWhateverTheirNames) {
  Router router(*store_, {});
  json task = json::parse(Example("table2_sea_j1.json"));
  // Quotes, a backslash and non-ASCII text: what the printer escapes (control characters are
  // refused in a name, issue 18).
  const std::string name = "arm \"B\"\\ 1 \u00e9 \u6a5f";
  task["name"] = name;
  const HttpResponse posted = router.Route(Request("POST", "/v1/jobs", task.dump()));
  ASSERT_EQ(posted.status, 202) << posted.Body();
  const std::string id = json::parse(posted.Body())["id"];
  store_->ClaimNext();
  store_->Finish(id, JobState::kSucceeded, R"({"savings_vs_rigid": 0.125, "stiffness": [0.5, 2]})",
                 "", {0.125, "[0.5,2]"});
  const HttpResponse got = router.Route(Request("GET", "/v1/jobs?limit=1"));
  ASSERT_EQ(got.status, 200);
  const json page = json::parse(got.Body());
  EXPECT_EQ(got.Body(), page.dump());  // byte for byte what nlohmann prints
  const json& job = page["jobs"][0];
  EXPECT_EQ(job["name"], name);
  EXPECT_EQ(job["id"], id);
  EXPECT_EQ(job["status"], "succeeded");
  EXPECT_EQ(job["savings_vs_rigid"], 0.125);
  EXPECT_EQ(job["stiffness"], json::parse("[0.5, 2]"));
  EXPECT_EQ(job["trajectory"], "fourier");
  EXPECT_EQ(page["next"], id);
}

TEST_F(RouterTest, UnknownThingsAre404And405) {
  Router router(*store_, {});
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/0123")).status, 404);
  EXPECT_EQ(router.Route(Request("GET", "/nothing")).status, 404);
  EXPECT_EQ(router.Route(Request("PUT", "/v1/jobs")).status, 405);
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 200);
}

TEST_F(RouterTest, TokensAndRoles) {
  std::string error;
  const auto tokens = TokenTable::Parse(
      "# lab tokens\nreader-token read\nlab-token submit\nroot-token admin # all\narm driver\n",
      &error);
  ASSERT_TRUE(tokens) << error;
  EXPECT_EQ(tokens->size(), 4u);
  RouterConfig config;
  config.tokens = tokens;
  Router router(*store_, config);
  const std::string task = Example("table2_sea_j1.json");
  auto as = [](const std::string& token) {
    return std::map<std::string, std::string>{{"authorization", "Bearer " + token}};
  };
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", task)).status, 401);
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", task, as("wrong"))).status, 401);
  const HttpResponse forbidden =
      router.Route(Request("POST", "/v1/jobs", task, as("reader-token")));
  EXPECT_EQ(forbidden.status, 403);
  EXPECT_EQ(json::parse(forbidden.Body())["error"]["code"], "forbidden");
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs", task, as("arm"))).status, 403);
  const HttpResponse ok = router.Route(Request("POST", "/v1/jobs", task, as("lab-token")));
  ASSERT_EQ(ok.status, 202);
  const std::string id = json::parse(ok.Body())["id"];
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/" + id, "", as("reader-token"))).status, 200);
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id, "", as("reader-token"))).status, 403);
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id, "", as("root-token"))).status, 200);
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 200);  // health needs no token
}

// Issue 18 item 6: the auth scheme is case-insensitive (RFC 9110 §11.1).
TEST_F(RouterTest, TheBearerSchemeIsCaseInsensitive) {
  std::string error;
  RouterConfig config;
  config.tokens = TokenTable::Parse("reader-token read\n", &error);
  Router router(*store_, config);
  for (const char* scheme : {"Bearer", "bearer", "BEARER", "bEaReR"}) {
    const auto headers = std::map<std::string, std::string>{
        {"authorization", std::string(scheme) + " reader-token"}};
    EXPECT_EQ(router.Route(Request("GET", "/v1/jobs", "", headers)).status, 200) << scheme;
  }
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs", "", {{"authorization", "Basic reader-token"}}))
                .status,
            401);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs", "", {{"authorization", "Bearerreader-token"}}))
                .status,
            401);
}

// Issue 18 item 6: `limit=%31` is `limit=1`.
TEST_F(RouterTest, QueryValuesArePercentDecoded) {
  Router router(*store_, {});
  for (int i = 0; i < 3; ++i)
    router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json")));
  const HttpResponse one = router.Route(Request("GET", "/v1/jobs?limit=%31"));
  ASSERT_EQ(one.status, 200) << one.body;
  EXPECT_EQ(json::parse(one.body)["jobs"].size(), 1u);
  const HttpResponse bad = router.Route(Request("GET", "/v1/jobs?limit=%3"));
  EXPECT_EQ(bad.status, 400);  // a stray % stays, and "%3" is no integer
}

// Issue 18 item 6: what `Expect: 100-continue` is answered with before the body is read.
TEST_F(RouterTest, PreauthorizeRefusesAMissingOrWeakTokenBeforeTheBody) {
  std::string error;
  RouterConfig config;
  config.tokens = TokenTable::Parse("reader-token read\nlab-token submit\n", &error);
  Router router(*store_, config);
  const auto as = [](const std::string& token) {
    return std::map<std::string, std::string>{{"authorization", "Bearer " + token}};
  };
  const auto none = router.Preauthorize(Request("POST", "/v1/jobs"));
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  const auto weak = router.Preauthorize(Request("POST", "/v1/jobs", "", as("reader-token")));
  ASSERT_TRUE(weak);
  EXPECT_EQ(weak->status, 403);
  EXPECT_FALSE(router.Preauthorize(Request("POST", "/v1/jobs", "", as("lab-token"))));
  EXPECT_FALSE(router.Preauthorize(Request("GET", "/healthz")));
}

// Issue 18 item 5: a store that refuses writes takes no work.
TEST_F(RouterTest, HealthReportsTheStoreState) {
  StoreHealth health;
  RouterConfig config;
  config.hooks.store_health = [&health] { return health.state(); };
  Router router(*store_, config);
  const HttpResponse ok = router.Route(Request("GET", "/healthz"));
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(json::parse(ok.body)["store"]["state"], "ok");
  health.Failed("database or disk is full");
  const HttpResponse failing = router.Route(Request("GET", "/healthz"));
  EXPECT_EQ(failing.status, 503);
  const json f = json::parse(failing.body);
  EXPECT_EQ(f["status"], "store_failing");
  EXPECT_EQ(f["store"]["state"], "failing");
  EXPECT_EQ(f["store"]["error"], "database or disk is full");
  EXPECT_GT(f["store"]["since_ms"].get<std::int64_t>(), 0);
  health.Succeeded();
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 200);
}

TEST(TokenTable, BadLinesAreNamed) {
  std::string error;
  EXPECT_FALSE(TokenTable::Parse("good read\nbad-one\n", &error));
  EXPECT_NE(error.find("line 2"), std::string::npos);
  EXPECT_FALSE(TokenTable::Parse("t writer\n", &error));
  EXPECT_NE(error.find("unknown role"), std::string::npos);
}

TEST_F(RouterTest, HooksHearOfSubmitsAndCancelsButNotOfARetriedSubmit) {
  std::vector<std::string> submitted, cancelled;
  RouterConfig config;
  config.hooks.submitted = [&](const std::string& id) { submitted.push_back(id); };
  config.hooks.cancelled = [&](const std::string& id) { cancelled.push_back(id); };
  Router router(*store_, config);
  const auto post =
      Request("POST", "/v1/jobs", Example("table2_sea_j1.json"), {{"idempotency-key", "k1"}});
  const std::string id = json::parse(router.Route(post).Body())["id"];
  router.Route(post);
  EXPECT_EQ(submitted, std::vector<std::string>{id});
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id)).status, 200);
  EXPECT_EQ(cancelled, std::vector<std::string>{id});
  EXPECT_EQ(router.Route(Request("DELETE", "/v1/jobs/" + id)).status, 409);
  EXPECT_EQ(cancelled.size(), 1u);
}

TEST_F(RouterTest, EventsOfAKnownJobBecomeAStreamAndTheSnapshotCarriesItsState) {
  Router router(*store_, {});
  const std::string id = json::parse(
      router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json"))).Body())["id"];
  const HttpResponse stream = router.Route(Request("GET", "/v1/jobs/" + id + "/events"));
  EXPECT_EQ(stream.stream_job, id);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/nope/events")).status, 404);
  EXPECT_EQ(router.Route(Request("POST", "/v1/jobs/" + id + "/events")).status, 405);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/" + id + "/other")).status, 404);
  EXPECT_EQ(json::parse(*router.StateEventOf(id))["status"], "queued");
  ASSERT_TRUE(store_->ClaimNext());
  store_->Finish(id, JobState::kFailed, "",
                 R"({"error": {"code": "worker_crashed", "message": "killed"}})", {});
  const json failed = json::parse(*router.StateEventOf(id));
  EXPECT_EQ(failed["status"], "failed");
  EXPECT_EQ(failed["error"]["code"], "worker_crashed");
  EXPECT_FALSE(router.StateEventOf("nope"));
}

TEST_F(RouterTest, HealthMetricsAndOpenApi) {
  RouterConfig config;
  config.hooks.metrics = [] { return std::string("springtune_queue_depth 0\n"); };
  config.hooks.workers = [] { return 3; };
  Router router(*store_, config);
  const json health = json::parse(router.Route(Request("GET", "/healthz")).Body());
  EXPECT_EQ(health["workers"], 3);
  EXPECT_EQ(health["queued"], 0);
  const HttpResponse metrics = router.Route(Request("GET", "/metrics"));
  EXPECT_EQ(metrics.content_type, "text/plain; version=0.0.4");
  EXPECT_EQ(metrics.Body(), "springtune_queue_depth 0\n");
  const HttpResponse api = router.Route(Request("GET", "/v1/openapi.json"));
  ASSERT_EQ(api.status, 200);
  EXPECT_TRUE(json::parse(api.Body())["paths"].contains("/v1/jobs/{id}/events"));
  EXPECT_EQ(router.Route(Request("POST", "/healthz")).status, 405);
}

TEST_F(RouterTest, DrainingRefusesNewJobsWith503AndHealthSaysSo) {
  Router router(*store_, {});
  router.SetDraining(true);
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 503);
  const HttpResponse post =
      router.Route(Request("POST", "/v1/jobs", Example("table2_sea_j1.json")));
  EXPECT_EQ(post.status, 503);
  EXPECT_EQ(json::parse(post.Body())["error"]["code"], "unavailable");
  EXPECT_EQ(store_->Count(JobState::kQueued), 0);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs")).status, 200);  // reads go on
}

TEST_F(RouterTest, WithTokensHealthAndOpenApiStayOpenButMetricsAndEventsNeedRead) {
  RouterConfig config;
  std::string error;
  config.tokens = TokenTable::Parse("r0 read\nd0 driver\n", &error);
  Router router(*store_, config);
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 200);
  EXPECT_EQ(router.Route(Request("GET", "/v1/openapi.json")).status, 200);
  EXPECT_EQ(router.Route(Request("GET", "/metrics")).status, 401);
  EXPECT_EQ(router.Route(Request("GET", "/metrics", "", {{"authorization", "Bearer d0"}})).status,
            403);
  EXPECT_EQ(router.Route(Request("GET", "/metrics", "", {{"authorization", "Bearer r0"}})).status,
            200);
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/x/events")).status, 401);
}

}  // namespace
}  // namespace springtune::server

namespace springtune::server {
namespace {

TEST(RoutePatternTest, AnIdIsOneSegmentAndAStarAnyRest) {
  std::string id;
  EXPECT_TRUE(MatchesPattern("/v1/jobs/{id}", "/v1/jobs/abc", &id));
  EXPECT_EQ(id, "abc");
  EXPECT_FALSE(MatchesPattern("/v1/jobs/{id}", "/v1/jobs/", &id));  // a final segment is not ""
  EXPECT_FALSE(MatchesPattern("/v1/jobs/{id}", "/v1/jobs/abc/", &id));
  EXPECT_TRUE(MatchesPattern("/v1/jobs/{id}/task", "/v1/jobs//task", &id));
  EXPECT_EQ(id, "");
  EXPECT_FALSE(MatchesPattern("/v1/jobs/{id}/task", "/v1/jobs/abc/task/x", &id));
  EXPECT_TRUE(MatchesPattern("/assets/*", "/assets/", &id));
  EXPECT_TRUE(MatchesPattern("/assets/*", "/assets/a/b.js", &id));
  EXPECT_FALSE(MatchesPattern("/assets/*", "/assets", &id));
  EXPECT_FALSE(MatchesPattern("/v1/jobs", "/v1/jobs/", &id));
  EXPECT_FALSE(MatchesPattern("/healthz", "/healthz/", &id));
}

// The order of the checks the if-chain had, kept by the route table: an unknown path is 404
// before any token; a job's token before its method; any other route's method before its token.
TEST_F(RouterTest, TheRouteTableKeepsTheOrderOfChecks) {
  std::string error;
  RouterConfig config;
  config.tokens = TokenTable::Parse("rtok read\nstok submit\n", &error);
  ASSERT_TRUE(config.tokens) << error;
  Router router(*store_, config);
  const std::map<std::string, std::string> read = {{"authorization", "Bearer rtok"}};
  const std::map<std::string, std::string> submit = {{"authorization", "Bearer stok"}};
  auto allow = [](const HttpResponse& r) {
    for (const auto& [name, value] : r.headers) {
      if (name == "Allow") return value;
    }
    return std::string();
  };
  EXPECT_EQ(router.Route(Request("GET", "/v1/jobs/a/b")).status, 404);
  EXPECT_EQ(router.Route(Request("GET", "/v1/executions")).status, 404);
  EXPECT_EQ(router.Route(Request("PUT", "/v1/jobs")).status, 401);
  EXPECT_EQ(router.Route(Request("PUT", "/v1/jobs", "", read)).status, 403);
  const HttpResponse put = router.Route(Request("PUT", "/v1/jobs", "", submit));
  EXPECT_EQ(put.status, 405);
  EXPECT_EQ(allow(put), "GET, HEAD, POST");
  EXPECT_EQ(allow(router.Route(Request("PUT", "/v1/jobs/x", "", submit))), "GET, HEAD, DELETE");
  EXPECT_EQ(allow(router.Route(Request("GET", "/v1/jobs/x/dispatch", "", submit))), "POST");
  const HttpResponse head = router.Route(Request("HEAD", "/v1/jobs/x/dispatch", "", read));
  EXPECT_NE(head.Body().find("HEAD is not allowed"), std::string::npos) << head.Body();
  const HttpResponse metrics = router.Route(Request("POST", "/metrics"));
  EXPECT_EQ(metrics.status, 405);
  EXPECT_EQ(allow(metrics), "GET, HEAD");
  EXPECT_EQ(router.Route(Request("GET", "/metrics")).status, 401);
  // Executions: the token, then whether this daemon takes drivers at all, then the path.
  EXPECT_EQ(router.Route(Request("GET", "/v1/executions/a/b")).status, 401);
  EXPECT_EQ(router.Route(Request("GET", "/v1/executions/a/b", "", read)).status, 503);
  EXPECT_EQ(router.Route(Request("GET", "/v1/healthz")).status, 404);
  EXPECT_EQ(router.Route(Request("GET", "/healthz")).status, 200);
  EXPECT_EQ(router.Route(Request("GET", "/v1/whoami", "", read)).status, 200);
}

}  // namespace
}  // namespace springtune::server
