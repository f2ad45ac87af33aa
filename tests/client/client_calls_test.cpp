// Every call of the client library over a real socket (test_server.hpp on 127.0.0.1): the
// request it sends and how it decodes the answer, the server's error documents included, and
// answers that are not what API.md promises.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "client_fixtures.hpp"
#include "springtune/client/client.hpp"
#include "test_server.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;
using testing::CannedResponse;
using testing::JsonResponse;
using testing::kJob;
using testing::MakeClient;
using testing::RecordedRequest;
using testing::TestServer;

TEST(ClientCalls, SubmitSendsTheTaskAndDecodesTheAnswer) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = JsonResponse(202, {{"id", "j1"}, {"status", "queued"}});
    r.headers = {{"Location", "/v1/jobs/j1"}};
    return r;
  });
  ClientOptions options;
  options.token = "s3cret";
  Client client = MakeClient(server, options);
  const Outcome<JobRef> job = client.Submit(R"({"robot": {}})", "key-1");
  ASSERT_TRUE(job.ok()) << job.error().message;
  EXPECT_EQ(job->id, "j1");
  EXPECT_EQ(job->status, "queued");
  EXPECT_EQ(job->document, json({{"id", "j1"}, {"status", "queued"}}));

  const std::vector<RecordedRequest> requests = server.requests();
  ASSERT_EQ(requests.size(), 1u);
  const RecordedRequest& r = requests[0];
  EXPECT_EQ(r.method, "POST");
  EXPECT_EQ(r.target, "/v1/jobs");
  EXPECT_EQ(r.body, R"({"robot": {}})");
  EXPECT_EQ(r.headers.at("content-type"), "application/json");
  EXPECT_EQ(r.headers.at("authorization"), "Bearer s3cret");
  EXPECT_EQ(r.headers.at("idempotency-key"), "key-1");
  EXPECT_EQ(r.headers.at("host"), "127.0.0.1:" + std::to_string(server.port()));
}

TEST(ClientCalls, SubmitWithoutKeyOrTokenSendsNeither) {
  TestServer server([](const RecordedRequest&) {
    return JsonResponse(202, {{"id", "j"}, {"status", "queued"}});
  });
  Client client = MakeClient(server);
  ASSERT_TRUE(client.Submit("{}").ok());
  const RecordedRequest r = server.requests().at(0);
  EXPECT_EQ(r.headers.count("idempotency-key"), 0u);
  EXPECT_EQ(r.headers.count("authorization"), 0u);
}

TEST(ClientCalls, InvalidTaskIsTheServersErrorDocument) {
  TestServer server([](const RecordedRequest&) {
    return JsonResponse(400, {{"error",
                               {{"code", "invalid_value"},
                                {"message", "/index: expected J1, J2 or JT, got \"J4\""},
                                {"path", "/index"}}}});
  });
  Client client = MakeClient(server);
  const Outcome<JobRef> job = client.Submit(R"({"index": "J4"})");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.error().http_status, 400);
  EXPECT_EQ(job.error().code, "invalid_value");
  EXPECT_EQ(job.error().message, "/index: expected J1, J2 or JT, got \"J4\"");
  EXPECT_EQ(job.error().path, "/index");
}

TEST(ClientCalls, QueueFullSaysWhenToRetry) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r =
        JsonResponse(429, {{"error", {{"code", "queue_full"}, {"message", "full"}}}});
    r.headers = {{"Retry-After", "5"}, {"X-Request-Id", "r-42"}};
    return r;
  });
  Client client = MakeClient(server);
  const Outcome<JobRef> job = client.Submit("{}");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.error().code, "queue_full");
  EXPECT_EQ(job.error().message, "full (retry after 5 s)");
  EXPECT_EQ(job.error().request_id, "r-42");
}

TEST(ClientCalls, AnswerBeforeTheWholeBodyIsStillTheAnswer) {
  TestServer server(
      [](const RecordedRequest&) {
        CannedResponse r =
            JsonResponse(413, {{"error",
                                {{"code", "payload_too_large"},
                                 {"message", "the request body is larger than 1 MiB"}}}});
        r.close = true;
        return r;
      },
      true);
  Client client = MakeClient(server);
  const Outcome<JobRef> job = client.Submit(std::string(32 << 20, ' '));
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.error().http_status, 413) << job.error().message;
  EXPECT_EQ(job.error().code, "payload_too_large");
}

TEST(ClientCalls, GetJobAndResultDecodeTheJobDocument) {
  TestServer server([](const RecordedRequest& r) {
    if (r.target == "/v1/jobs/j1") return JsonResponse(200, kJob);
    if (r.target == "/v1/jobs/j2") {
      return JsonResponse(200, {{"id", "j2"},
                                {"status", "failed"},
                                {"error", {{"code", "infeasible"}, {"message", "out of reach"}}}});
    }
    if (r.target == "/v1/jobs/j3") return JsonResponse(200, {{"id", "j3"}, {"status", "running"}});
    return JsonResponse(404,
                        {{"error", {{"code", "not_found"}, {"message", "no job " + r.target}}}});
  });
  Client client = MakeClient(server);
  const Outcome<json> doc = client.GetJob("j1");
  ASSERT_TRUE(doc.ok()) << doc.error().message;
  EXPECT_EQ(*doc, kJob);

  const Outcome<JobResult> done = client.Result("j1");
  ASSERT_TRUE(done.ok()) << done.error().message;
  EXPECT_TRUE(done->finished());
  EXPECT_EQ(done->result, kJob["result"]);
  EXPECT_TRUE(done->error.is_null());

  const Outcome<JobResult> failed = client.Result("j2");
  ASSERT_TRUE(failed.ok()) << failed.error().message;
  EXPECT_EQ(failed->status, "failed");
  EXPECT_EQ(failed->error["code"], "infeasible");
  EXPECT_TRUE(failed->result.is_null());

  const Outcome<JobResult> running = client.Result("j3");
  ASSERT_TRUE(running.ok()) << running.error().message;
  EXPECT_FALSE(running->finished());

  const Outcome<json> unknown = client.GetJob("nope");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().http_status, 404);
  EXPECT_EQ(unknown.error().code, "not_found");
}

TEST(ClientCalls, IdsArePercentEncodedIntoOnePathSegment) {
  TestServer server([](const RecordedRequest&) { return JsonResponse(200, kJob); });
  Client client = MakeClient(server);
  ASSERT_TRUE(client.GetJob("../a b?c").ok());
  EXPECT_EQ(server.requests().at(0).target, "/v1/jobs/..%2Fa%20b%3Fc");
  const Outcome<json> empty = client.GetJob("");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error().code, kInvalidArgument);
}

TEST(ClientCalls, CancelListHealthMetricsOpenApi) {
  TestServer server([](const RecordedRequest& r) {
    if (r.method == "DELETE" && r.target == "/v1/jobs/j1") {
      return JsonResponse(200, {{"id", "j1"}, {"status", "cancelled"}});
    }
    if (r.method == "DELETE") {
      return JsonResponse(409,
                          {{"error", {{"code", "conflict"}, {"message", "already succeeded"}}}});
    }
    if (r.target.rfind("/v1/jobs?", 0) == 0 || r.target == "/v1/jobs") {
      return JsonResponse(200, {{"jobs",
                                 {{{"id", "j2"}, {"status", "queued"}, {"created_ms", 20}},
                                  {{"id", "j1"}, {"status", "running"}, {"created_ms", 10}}}},
                                {"next", "j1"}});
    }
    if (r.target == "/healthz")
      return JsonResponse(200, {{"status", "ok"}, {"workers", 2}, {"queued", 0}});
    if (r.target == "/v1/openapi.json") return JsonResponse(200, {{"openapi", "3.0.3"}});
    CannedResponse metrics;
    metrics.content_type = "text/plain; version=0.0.4";
    metrics.body = "springtune_queue_depth 0\n";
    return metrics;
  });
  Client client = MakeClient(server);

  const Outcome<JobRef> cancelled = client.Cancel("j1");
  ASSERT_TRUE(cancelled.ok()) << cancelled.error().message;
  EXPECT_EQ(cancelled->status, "cancelled");
  const Outcome<JobRef> conflict = client.Cancel("j0");
  ASSERT_FALSE(conflict.ok());
  EXPECT_EQ(conflict.error().http_status, 409);
  EXPECT_EQ(conflict.error().code, "conflict");

  const Outcome<JobPage> page = client.List(2, "j3");
  ASSERT_TRUE(page.ok()) << page.error().message;
  ASSERT_EQ(page->jobs.size(), 2u);
  EXPECT_EQ(page->jobs[0].id, "j2");
  EXPECT_EQ(page->jobs[0].status, "queued");
  EXPECT_EQ(page->jobs[0].created_ms, 20);
  EXPECT_EQ(page->next, "j1");
  ASSERT_TRUE(client.List().ok());

  const Outcome<HealthReport> health = client.Health();
  ASSERT_TRUE(health.ok()) << health.error().message;
  EXPECT_TRUE(health->ok());
  EXPECT_EQ(health->document["workers"], 2);

  const Outcome<std::string> metrics = client.Metrics();
  ASSERT_TRUE(metrics.ok()) << metrics.error().message;
  EXPECT_EQ(*metrics, "springtune_queue_depth 0\n");

  const Outcome<json> openapi = client.OpenApi();
  ASSERT_TRUE(openapi.ok()) << openapi.error().message;
  EXPECT_EQ((*openapi)["openapi"], "3.0.3");

  const std::vector<RecordedRequest> requests = server.requests();
  ASSERT_EQ(requests.size(), 7u);
  EXPECT_EQ(requests[2].target, "/v1/jobs?limit=2&before=j3");
  EXPECT_EQ(requests[3].target, "/v1/jobs");
  EXPECT_EQ(requests[4].target, "/healthz");
  EXPECT_EQ(requests[5].target, "/metrics");
  EXPECT_EQ(requests[5].headers.at("accept"), "text/plain");
  EXPECT_EQ(requests[6].target, "/v1/openapi.json");
  // All of it over one keep-alive connection.
  EXPECT_EQ(server.connections(), 1);
}

TEST(ClientCalls, DrainingHealthIsAnAnswer) {
  TestServer server([](const RecordedRequest&) {
    return JsonResponse(503, {{"status", "draining"}});
  });
  Client client = MakeClient(server);
  const Outcome<HealthReport> health = client.Health();
  ASSERT_TRUE(health.ok()) << health.error().message;
  EXPECT_FALSE(health->ok());
  EXPECT_EQ(health->http_status, 503);
  EXPECT_EQ(health->status, "draining");
}

TEST(ClientCalls, AnswerThatIsNotTheDocumentIsABadResponse) {
  TestServer server([](const RecordedRequest& r) {
    CannedResponse c;
    c.body = r.method == "POST" ? R"({"status": "queued"})" : "<html>";
    return c;
  });
  Client client = MakeClient(server);
  const Outcome<json> doc = client.GetJob("j1");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(doc.error().code, kBadResponse);
  EXPECT_NE(doc.error().message.find("not JSON"), std::string::npos) << doc.error().message;
  const Outcome<JobRef> job = client.Submit("{}");
  ASSERT_FALSE(job.ok());
  EXPECT_EQ(job.error().code, kBadResponse);
  EXPECT_NE(job.error().message.find(server.url()), std::string::npos) << job.error().message;
}

TEST(ClientCalls, CreateValidatesTheOptions) {
  ClientOptions bad_url;
  bad_url.server = "http://host:port";
  Outcome<Client> a = Client::Create(bad_url);
  ASSERT_FALSE(a.ok());
  EXPECT_EQ(a.error().code, kBadUrl);

  ClientOptions bad_token;
  bad_token.token = "abc\r\nX-Evil: 1";
  Outcome<Client> b = Client::Create(bad_token);
  ASSERT_FALSE(b.ok());
  EXPECT_EQ(b.error().code, kInvalidArgument);

  ClientOptions no_timeout;
  no_timeout.request_timeout = std::chrono::milliseconds(0);
  EXPECT_FALSE(Client::Create(no_timeout).ok());
}

}  // namespace
}  // namespace springtune::client
