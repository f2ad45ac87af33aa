// The encoded job documents (issue 17), through the pure router over a real SQLite store and a
// real driver hub: a cached read is byte-equal to an uncached one; the ETag gives 304 on
// If-None-Match; gzip (decoded here with zlib, and made only once a client asks for it) gives
// the same document; HEAD gives GET's
// header and no body; a cancel, a new execution and an execution's change of state are seen
// by the next read; the cache keeps to its bytes.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/server/driver_hub.hpp"
#include "springtune/server/encoded_document.hpp"
#include "springtune/server/job_document_cache.hpp"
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

std::string Gunzip(const std::string& in) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::string out;
  char chunk[16384];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  int rc = Z_OK;
  for (int i = 0; i < 100000 && rc == Z_OK; ++i) {
    z.next_out = reinterpret_cast<Bytef*>(chunk);
    z.avail_out = sizeof chunk;
    rc = inflate(&z, Z_NO_FLUSH);
    out.append(chunk, sizeof chunk - z.avail_out);
  }
  inflateEnd(&z);
  EXPECT_EQ(rc, Z_STREAM_END);
  return out;
}

std::string Header(const HttpResponse& r, const std::string& name) {
  for (const auto& [key, value] : r.headers) {
    if (key == name) return value;
  }
  return "";
}

class RouterCacheTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char tmpl[] = "/tmp/springtune-cache-XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    store_ = OpenSqliteJobStore(dir_ + "/jobs.db");
    // A succeeded job with a real result (a few KB: worth gzip), as a worker would leave it.
    const std::string task = Example("table2_sea_j1.json");
    const auto parsed = proto::ParseTask(task);
    ASSERT_TRUE(parsed.ok());
    const auto solved = proto::SolveTask(*parsed.task, nullptr);
    ASSERT_TRUE(solved.result);
    done_ = store_->Submit(task, "", {}).job.id;
    store_->ClaimNext();
    store_->Finish(done_, JobState::kSucceeded, solved.result->dump(), "",
                   proto::ListFieldsOf(*solved.result));
  }
  void TearDown() override {
    store_.reset();
    std::filesystem::remove_all(dir_);
  }
  static HttpRequest Get(const std::string& target, std::map<std::string, std::string> headers = {},
                         const std::string& method = "GET") {
    return HttpRequest{method, target, std::move(headers), ""};
  }

  std::string dir_, done_;
  std::unique_ptr<JobStore> store_;
};

TEST_F(RouterCacheTest, CachedAndUncachedReadsAreByteEqual) {
  Router uncached(*store_, {});
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router cached(*store_, config);
  const HttpResponse plain = uncached.Route(Get("/v1/jobs/" + done_));
  ASSERT_EQ(plain.status, 200);
  const HttpResponse first = cached.Route(Get("/v1/jobs/" + done_));
  const HttpResponse second = cached.Route(Get("/v1/jobs/" + done_));
  EXPECT_EQ(cache.hits(), 1u);
  EXPECT_EQ(cache.entries(), 1u);
  EXPECT_EQ(first.Body(), plain.Body());
  EXPECT_EQ(second.Body(), plain.Body());
  EXPECT_EQ(Header(second, "ETag"), Header(plain, "ETag"));
  EXPECT_EQ(second.shared_body.get(), first.shared_body.get());  // one buffer, not copies
  const json doc = json::parse(second.Body());
  EXPECT_EQ(doc["status"], "succeeded");
  EXPECT_TRUE(doc["result"].contains("stiffness"));
  EXPECT_TRUE(doc["executions"].empty());
}

TEST_F(RouterCacheTest, TheETagGives304OnIfNoneMatch) {
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router router(*store_, config);
  const HttpResponse got = router.Route(Get("/v1/jobs/" + done_));
  const std::string etag = Header(got, "ETag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(etag.front(), '"');
  const HttpResponse same = router.Route(Get("/v1/jobs/" + done_, {{"if-none-match", etag}}));
  EXPECT_EQ(same.status, 304);
  EXPECT_TRUE(same.Body().empty());
  EXPECT_EQ(Header(same, "ETag"), etag);
  EXPECT_EQ(router.Route(Get("/v1/jobs/" + done_, {{"if-none-match", "\"x\", W/" + etag}})).status,
            304);
  EXPECT_EQ(router.Route(Get("/v1/jobs/" + done_, {{"if-none-match", "\"other\""}})).status, 200);
  // A queued job has an ETag too, and a new one once it changed.
  const std::string id = store_->Submit(Example("table2_sea_j1.json"), "", {}).job.id;
  const std::string queued = Header(router.Route(Get("/v1/jobs/" + id)), "ETag");
  EXPECT_EQ(router.Route(Get("/v1/jobs/" + id, {{"if-none-match", queued}})).status, 304);
  store_->ClaimNext();
  EXPECT_EQ(router.Route(Get("/v1/jobs/" + id, {{"if-none-match", queued}})).status, 200);
}

TEST_F(RouterCacheTest, GzipDecodesToTheSameDocument) {
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router router(*store_, config);
  const HttpResponse plain = router.Route(Get("/v1/jobs/" + done_));
  const HttpResponse zipped =
      router.Route(Get("/v1/jobs/" + done_, {{"accept-encoding", "br, gzip;q=0.8"}}));
  ASSERT_EQ(zipped.status, 200);
  EXPECT_EQ(Header(zipped, "Content-Encoding"), "gzip");
  EXPECT_EQ(Header(zipped, "Vary"), "Accept-Encoding");
  EXPECT_LT(zipped.Body().size(), plain.Body().size());
  EXPECT_EQ(Gunzip(zipped.Body()), plain.Body());
  EXPECT_NE(Header(zipped, "ETag"), Header(plain, "ETag"));
  EXPECT_EQ(router
                .Route(Get("/v1/jobs/" + done_, {{"accept-encoding", "gzip"},
                                                 {"if-none-match", Header(zipped, "ETag")}}))
                .status,
            304);
  // Refused gzip, or none asked: the identity bytes.
  const HttpResponse refused =
      router.Route(Get("/v1/jobs/" + done_, {{"accept-encoding", "gzip;q=0, *"}}));
  EXPECT_EQ(Header(refused, "Content-Encoding"), "");
  EXPECT_EQ(refused.Body(), plain.Body());
}

TEST_F(RouterCacheTest, GzipIsMadeOnceWhenFirstAskedFor) {
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router router(*store_, config);
  const HttpResponse plain = router.Route(Get("/v1/jobs/" + done_));
  const std::size_t identity_bytes = cache.bytes();
  EXPECT_FALSE(cache.Find(done_)->gzip);  // no client has asked for it yet
  EXPECT_EQ(Header(plain, "Vary"), "Accept-Encoding");
  const HttpResponse first = router.Route(Get("/v1/jobs/" + done_, {{"accept-encoding", "gzip"}}));
  ASSERT_TRUE(cache.Find(done_)->gzip);
  EXPECT_GT(cache.bytes(), identity_bytes);  // the cache charges for the gzip form too
  EXPECT_EQ(cache.entries(), 1u);
  const HttpResponse second = router.Route(Get("/v1/jobs/" + done_, {{"accept-encoding", "gzip"}}));
  EXPECT_EQ(second.shared_body.get(), first.shared_body.get());  // made once, then shared
  EXPECT_EQ(Gunzip(second.Body()), plain.Body());
  // The identity bytes stay the very buffer they were.
  EXPECT_EQ(router.Route(Get("/v1/jobs/" + done_)).shared_body.get(), plain.shared_body.get());
}

TEST_F(RouterCacheTest, HeadIsGetWithoutTheStreamAndWithTheSameHeaders) {
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router router(*store_, config);
  const HttpResponse get = router.Route(Get("/v1/jobs/" + done_));
  const HttpResponse head = router.Route(Get("/v1/jobs/" + done_, {}, "HEAD"));
  EXPECT_EQ(head.status, 200);
  EXPECT_EQ(head.Body(), get.Body());  // the session sends its length, not its bytes
  EXPECT_EQ(Header(head, "ETag"), Header(get, "ETag"));
  EXPECT_EQ(router.Route(Get("/healthz", {}, "HEAD")).status, 200);
  EXPECT_EQ(router.Route(Get("/v1/jobs", {}, "HEAD")).status, 200);
  EXPECT_EQ(router.Route(Get("/v1/jobs/nope", {}, "HEAD")).status, 404);
  const HttpResponse events = router.Route(Get("/v1/jobs/" + done_ + "/events", {}, "HEAD"));
  EXPECT_EQ(events.status, 200);
  EXPECT_TRUE(events.stream_job.empty());
  EXPECT_EQ(events.content_type, "text/event-stream");
  const HttpResponse post_only = router.Route(Get("/v1/jobs/" + done_ + "/dispatch", {}, "HEAD"));
  EXPECT_EQ(post_only.status, 405);
  EXPECT_NE(post_only.Body().find("HEAD is not allowed"), std::string::npos);
  EXPECT_EQ(Header(router.Route(Get("/v1/jobs", {}, "PUT")), "Allow"), "GET, HEAD, POST");
}

TEST_F(RouterCacheTest, ACancelIsSeenByTheNextRead) {
  JobDocumentCache cache(1 << 20);
  RouterConfig config;
  config.cache = &cache;
  Router router(*store_, config);
  const std::string id = store_->Submit(Example("table2_sea_j1.json"), "", {}).job.id;
  EXPECT_EQ(json::parse(router.Route(Get("/v1/jobs/" + id)).Body())["status"], "queued");
  EXPECT_EQ(json::parse(router.Route(Get("/v1/jobs/" + id)).Body())["status"], "queued");
  ASSERT_EQ(router.Route(Get("/v1/jobs/" + id, {}, "DELETE")).status, 200);
  EXPECT_EQ(json::parse(router.Route(Get("/v1/jobs/" + id)).Body())["status"], "cancelled");
  EXPECT_EQ(cache.entries(), 1u);  // final now: cached
  EXPECT_EQ(json::parse(router.Route(Get("/v1/jobs/" + id)).Body())["status"], "cancelled");
}

TEST_F(RouterCacheTest, ANewExecutionAndItsChangesAreSeenByTheNextRead) {
  JobDocumentCache cache(1 << 20);
  DriverHubOptions hub_options;
  hub_options.executions_changed = [&cache](const std::string& job) { cache.Invalidate(job); };
  DriverHub hub(*store_, hub_options);
  RouterConfig config;
  config.cache = &cache;
  config.drivers = &hub;
  Router router(*store_, config);
  auto executions = [&] {
    return json::parse(router.Route(Get("/v1/jobs/" + done_)).Body())["executions"];
  };
  EXPECT_TRUE(executions().empty());
  EXPECT_EQ(cache.entries(), 1u);
  auto link = std::make_shared<SilentLink>();
  ASSERT_FALSE(hub.Register(TwoJointHello(), link));
  HttpRequest dispatch = Get("/v1/jobs/" + done_ + "/dispatch", {}, "POST");
  dispatch.body = R"({"driver": "arm-1", "cycles": 1})";
  const HttpResponse out = router.Route(dispatch);
  ASSERT_EQ(out.status, 202) << out.Body();
  const std::string execution = json::parse(out.Body())["execution"];
  const json after = executions();
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0]["id"], execution);
  EXPECT_EQ(after[0]["status"], "dispatched");
  hub.OnMessage("arm-1", driver::Accepted{execution, {0.0, 0.0}});
  EXPECT_EQ(executions()[0]["status"], "running");
  hub.Unregister("arm-1", link.get(), "gone");
  EXPECT_EQ(executions()[0]["status"], "aborted");
}

TEST_F(RouterCacheTest, TheCacheKeepsToItsBytesAndRefusesAStaleDocument) {
  const EncodedDocument doc = WithGzip(EncodeDocument(std::string(3000, 'x')));
  ASSERT_TRUE(doc.gzip);
  auto shared = std::make_shared<const EncodedDocument>(doc);
  const std::size_t one = doc.bytes() + 1;  // and the one-letter id
  JobDocumentCache cache(2 * one + one / 2);
  cache.Put("a", shared, cache.epoch());
  cache.Put("b", shared, cache.epoch());
  EXPECT_TRUE(cache.Find("a"));  // now the more recent of the two
  cache.Put("c", shared, cache.epoch());
  EXPECT_EQ(cache.entries(), 2u);
  EXPECT_LE(cache.bytes(), 2 * one + one / 2);
  EXPECT_FALSE(cache.Find("b"));  // the least recently used went
  EXPECT_TRUE(cache.Find("a"));
  const std::uint64_t before = cache.epoch();
  cache.Invalidate("a");
  EXPECT_FALSE(cache.Find("a"));
  cache.Put("a", shared, before);  // read before the invalidation: maybe stale
  EXPECT_FALSE(cache.Find("a"));
  JobDocumentCache tiny(one - 1);
  tiny.Put("a", shared, tiny.epoch());
  EXPECT_EQ(tiny.entries(), 0u);
}

TEST(EncodedDocumentTest, AcceptEncodingAndIfNoneMatchAreReadAsTheRfcSays) {
  EXPECT_TRUE(AcceptsGzip("gzip"));
  EXPECT_TRUE(AcceptsGzip("deflate, GZIP;q=0.5"));
  EXPECT_TRUE(AcceptsGzip("*"));
  EXPECT_FALSE(AcceptsGzip(""));
  EXPECT_FALSE(AcceptsGzip("br, deflate"));
  EXPECT_FALSE(AcceptsGzip("gzip;q=0"));
  EXPECT_FALSE(AcceptsGzip("gzip;q=0.000, *"));
  EXPECT_FALSE(AcceptsGzip("*;q=0"));
  EXPECT_TRUE(NoneMatchHits("\"a\", \"b\"", "\"b\""));
  EXPECT_TRUE(NoneMatchHits("W/\"b\"", "\"b\""));
  EXPECT_TRUE(NoneMatchHits("*", "\"b\""));
  EXPECT_FALSE(NoneMatchHits("\"a\"", "\"b\""));
  EXPECT_FALSE(NoneMatchHits("", "\"b\""));
  EXPECT_EQ(EncodeDocument("x").etag, EncodeDocument("x").etag);
  EXPECT_NE(EncodeDocument("x").etag, EncodeDocument("y").etag);
  EXPECT_FALSE(EncodeDocument(std::string(3000, 'x')).gzip);  // made when asked for
  EXPECT_FALSE(WithGzip(EncodeDocument("x")).gzip);           // too small to gain
}

}  // namespace
}  // namespace springtune::server
