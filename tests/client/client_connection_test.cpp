// The client library's connection over a real socket (test_server.hpp on 127.0.0.1): the SSE
// stream read as it comes, keep-alive reuse and the reconnection after the server closed, the
// timeouts, and a server that is not there.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "client_fixtures.hpp"
#include "springtune/client/client.hpp"
#include "test_server.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;
using std::chrono::milliseconds;
using testing::CannedResponse;
using testing::EventStream;
using testing::JsonResponse;
using testing::kJob;
using testing::MakeClient;
using testing::RecordedRequest;
using testing::TestServer;

TEST(ClientConnection, ReconnectsAfterConnectionClose) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = JsonResponse(200, kJob);
    r.close = true;
    return r;
  });
  Client client = MakeClient(server);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(client.GetJob("j1").ok()) << i;
  EXPECT_EQ(server.connections(), 3);
}

// The daemon drops an idle keep-alive connection without a word; the client must notice
// (before sending, or when its request finds the connection dead) and use a new one.
TEST(ClientConnection, ReconnectsAfterTheServerSilentlyClosedAKeepAliveConnection) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = JsonResponse(200, kJob);
    r.drop = true;
    return r;
  });
  Client client = MakeClient(server);
  ASSERT_TRUE(client.GetJob("j1").ok());
  // At once (the close may still be on its way), and after the close has surely arrived.
  const Outcome<json> at_once = client.GetJob("j1");
  ASSERT_TRUE(at_once.ok()) << at_once.error().message;
  std::this_thread::sleep_for(milliseconds(100));
  const Outcome<json> later = client.GetJob("j1");
  ASSERT_TRUE(later.ok()) << later.error().message;
  std::this_thread::sleep_for(milliseconds(100));
  // A POST without a key must never be sent twice, but after a close the client has seen it
  // goes out on a new connection.
  const Outcome<JobRef> submit = client.Submit("{}");
  ASSERT_TRUE(submit.ok()) << submit.error().message;
  EXPECT_EQ(server.connections(), 4);
  EXPECT_EQ(server.requests().size(), 4u);
}

TEST(ClientConnection, WatchDeliversEventsSplitAnywhereAcrossChunks) {
  const std::string stream =
      "event: state\r\ndata: {\"id\": \"j1\", \"status\": \"queued\"}\r\n\r\n"
      ": keep-alive\r\n\r\n"
      "event: state\ndata: {\"id\": \"j1\", \"status\": \"running\"}\n\n"
      "event: progress\ndata: {\"harmonics\": 1, \"iteration\": 1,\ndata: \"objective\": 0.5, "
      "\"infeasibility\": 0.0}\n\n"
      "event: state\ndata: {\"id\": \"j1\", \"status\": \"succeeded\"}\n\n";
  // Chunks cut in the middle of a field name, between CR and LF, and inside the JSON.
  std::vector<std::string> chunks;
  std::size_t at = 0;
  const std::size_t sizes[] = {3, 9, 1, 16, 2, 40, 7, 5, 11};
  for (std::size_t i = 0; at < stream.size(); ++i) {
    const std::size_t n = std::min(sizes[i % 9], stream.size() - at);
    chunks.push_back(stream.substr(at, n));
    at += n;
  }
  TestServer server([&](const RecordedRequest& r) {
    if (r.target == "/v1/jobs/j1/events") return EventStream(chunks);
    return JsonResponse(200, kJob);
  });
  Client client = MakeClient(server);
  std::vector<std::pair<std::string, json>> seen;
  const Outcome<WatchSummary> watch = client.Watch("j1", [&](const std::string& e, const json& d) {
    seen.emplace_back(e, d);
    return true;
  });
  ASSERT_TRUE(watch.ok()) << watch.error().message;
  EXPECT_TRUE(watch->finished());
  EXPECT_FALSE(watch->stopped);
  EXPECT_EQ(watch->status, "succeeded");
  EXPECT_EQ(watch->events, 4u);
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_EQ(seen[0].first, "state");
  EXPECT_EQ(seen[0].second, json({{"id", "j1"}, {"status", "queued"}}));
  EXPECT_EQ(seen[1].second["status"], "running");
  EXPECT_EQ(seen[2].first, "progress");
  EXPECT_EQ(seen[2].second,
            json({{"harmonics", 1}, {"iteration", 1}, {"objective", 0.5}, {"infeasibility", 0.0}}));
  EXPECT_EQ(seen[3].second["status"], "succeeded");
  EXPECT_EQ(server.requests().at(0).headers.at("accept"), "text/event-stream");

  // The stream ended cleanly (last chunk): the connection is reused.
  ASSERT_TRUE(client.GetJob("j1").ok());
  EXPECT_EQ(server.connections(), 1);
}

TEST(ClientConnection, WatchHandsOnEachEventAsItArrives) {
  // The second event comes a long while after the first; a callback that stops at the first
  // must return long before it.
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = EventStream({"event: state\ndata: {\"status\": \"running\"}\n\n",
                                    "event: state\ndata: {\"status\": \"succeeded\"}\n\n"});
    r.chunk_pause = milliseconds(1500);
    return r;
  });
  Client client = MakeClient(server);
  const auto start = std::chrono::steady_clock::now();
  const Outcome<WatchSummary> watch =
      client.Watch("j1", [](const std::string&, const json&) { return false; });
  const auto took = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(watch.ok()) << watch.error().message;
  EXPECT_TRUE(watch->stopped);
  EXPECT_FALSE(watch->finished());
  EXPECT_EQ(watch->status, "running");
  EXPECT_LT(took, milliseconds(1000));
}

TEST(ClientConnection, WatchOfAnUnknownJobIsTheErrorDocument) {
  TestServer server([](const RecordedRequest&) {
    return JsonResponse(404, {{"error", {{"code", "not_found"}, {"message", "no job x"}}}});
  });
  Client client = MakeClient(server);
  const Outcome<WatchSummary> watch = client.Watch("x", nullptr);
  ASSERT_FALSE(watch.ok());
  EXPECT_EQ(watch.error().http_status, 404);
  EXPECT_EQ(watch.error().code, "not_found");
  EXPECT_EQ(watch.error().message, "no job x");
  // A non-stream answer was read whole: the connection stays usable.
  EXPECT_FALSE(client.GetJob("x").ok());
  EXPECT_EQ(server.connections(), 1);
}

TEST(ClientConnection, WatchThatEndsEarlyIsNotFinished) {
  TestServer server([](const RecordedRequest&) {
    return EventStream({"event: state\ndata: {\"status\": \"running\"}\n\n"});
  });
  Client client = MakeClient(server);
  const Outcome<WatchSummary> watch = client.Watch("j1", nullptr);
  ASSERT_TRUE(watch.ok()) << watch.error().message;
  EXPECT_EQ(watch->status, "running");
  EXPECT_FALSE(watch->finished());
}

TEST(ClientConnection, WatchTimesOutWhenTheStreamFallsSilent) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = EventStream({": keep-alive\n\n", "event: state\ndata: {}\n\n"});
    r.chunk_pause = milliseconds(800);
    return r;
  });
  ClientOptions options;
  options.watch_idle_timeout = milliseconds(200);
  Client client = MakeClient(server, options);
  const Outcome<WatchSummary> watch = client.Watch("j1", nullptr);
  ASSERT_FALSE(watch.ok());
  EXPECT_EQ(watch.error().code, kTimeout);
  EXPECT_EQ(watch.error().http_status, 0);
  EXPECT_NE(watch.error().message.find("no data from " + server.url() + " for 0.2 s"),
            std::string::npos)
      << watch.error().message;
}

TEST(ClientConnection, RequestTimeoutNamesTheServerAndTheCall) {
  TestServer server([](const RecordedRequest&) {
    CannedResponse r = JsonResponse(200, kJob);
    r.stall = milliseconds(600);
    return r;
  });
  ClientOptions options;
  options.request_timeout = milliseconds(150);
  Client client = MakeClient(server, options);
  const Outcome<json> doc = client.GetJob("j1");
  ASSERT_FALSE(doc.ok());
  EXPECT_EQ(doc.error().code, kTimeout);
  EXPECT_EQ(doc.error().message,
            "no answer from " + server.url() + " to GET /v1/jobs/j1 within 0.15 s");
}

TEST(ClientConnection, ConnectionRefusedNamesTheServer) {
  ClientOptions options;
  options.server = "http://127.0.0.1:" + std::to_string(testing::UnusedPort());
  Outcome<Client> client = Client::Create(options);
  ASSERT_TRUE(client.ok());
  const Outcome<HealthReport> health = client->Health();
  ASSERT_FALSE(health.ok());
  EXPECT_EQ(health.error().http_status, 0);
  EXPECT_EQ(health.error().code, kUnreachable);
  EXPECT_EQ(health.error().message, "cannot connect to " + options.server + ": Connection refused");
}

}  // namespace
}  // namespace springtune::client
