// libFuzzer target: the daemon's HTTP request path without the socket. Raw bytes go through
// Beast's request parser with the daemon's limits (16 KiB of header, 1 MiB of body), then
// through what the session does with a parsed request (server/src/beast_request.hpp:
// Preauthorize for `Expect: 100-continue`, the router's HttpRequest, the WebSocket handshake
// check of a driver upgrade) into the real Router, over a real SQLite store in a temp folder,
// with tokens, a driver hub, the document cache and a small dashboard folder. In the bytes,
// JOBID stands for the id of a succeeded job stored at start-up (the result of
// examples/table2_sea_j1.json, solved once), so that the fuzzer reaches a job's document, its
// task, its executions and its dispatch, which it could not guess the id of.
// The router must never throw or crash, and every error answer must be the contract's error
// document (JSON with error.code). Seeded from tests/fuzz/corpus/http.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "beast_request.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/server/driver_hub.hpp"
#include "springtune/server/job_document_cache.hpp"
#include "springtune/server/router.hpp"
#include "springtune/server/static_assets.hpp"

namespace http = boost::beast::http;
namespace server = springtune::server;

namespace {

struct World {
  std::unique_ptr<server::JobStore> store;
  std::unique_ptr<server::DriverHub> hub;
  std::unique_ptr<server::JobDocumentCache> cache;
  std::optional<server::StaticAssets> assets;
  std::unique_ptr<server::Router> router;
  std::string job;
  std::string dir;  // removed at exit
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Built once: the store and the job on it outlive every input (the fuzzer's submits pile up in
// it, as a daemon's do; the queue's cap answers 429 once it is full).
World& TheWorld() {
  static World* world = [] {
    spdlog::set_level(spdlog::level::off);
    auto* w = new World;
    char tmpl[] = "/tmp/springtune-fuzz-http-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) std::abort();
    const std::string dir = tmpl;
    w->dir = dir;
    std::atexit([] { std::filesystem::remove_all(TheWorld().dir); });
    w->store = server::OpenSqliteJobStore(dir + "/jobs.db");
    const std::string task =
        ReadFile(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j1.json");
    const auto parsed = springtune::proto::ParseTask(task);
    if (!parsed.ok()) std::abort();
    const auto solved = springtune::proto::SolveTask(*parsed.task);
    if (!solved.result) std::abort();
    w->job = w->store->Submit(task, "", {}).job.id;
    w->store->ClaimNext();
    w->store->Finish(w->job, server::JobState::kSucceeded, solved.result->dump(), "",
                     springtune::proto::ListFieldsOf(*solved.result));
    std::filesystem::create_directories(dir + "/dashboard/assets");
    std::ofstream(dir + "/dashboard/index.html") << "<!doctype html><title>springtune</title>";
    std::ofstream(dir + "/dashboard/assets/app.js") << "export {};";
    std::string error;
    w->assets = server::StaticAssets::Load(dir + "/dashboard", &error);
    if (!w->assets) std::abort();
    w->hub = std::make_unique<server::DriverHub>(*w->store, server::DriverHubOptions{});
    w->cache = std::make_unique<server::JobDocumentCache>(1u << 20);
    server::RouterConfig config;
    config.max_queued = 64;
    config.tokens =
        server::TokenTable::Parse("s3cret submit,read,driver,admin\nreader read\n", &error);
    if (!config.tokens) std::abort();
    config.drivers = w->hub.get();
    config.dashboard = &*w->assets;
    config.cache = w->cache.get();
    config.hooks.metrics = [] { return std::string("# metrics\n"); };
    config.hooks.workers = [] { return 1; };
    w->router = std::make_unique<server::Router>(*w->store, std::move(config));
    return w;
  }();
  return *world;
}

void CheckAnswer(const server::HttpResponse& response) {
  if (response.status < 100 || response.status > 599) std::abort();
  if (response.status < 400 || response.content_type != "application/json") return;
  const auto doc = nlohmann::json::parse(response.Body(), nullptr, false);
  if (!doc.is_object() || !doc.contains("error") || !doc["error"].is_object() ||
      !doc["error"].contains("code") || !doc["error"]["code"].is_string()) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  World& world = TheWorld();
  std::string bytes(reinterpret_cast<const char*>(data), size);
  for (std::size_t at = bytes.find("JOBID"); at != std::string::npos;
       at = bytes.find("JOBID", at + world.job.size())) {
    bytes.replace(at, 5, world.job);
  }
  http::request_parser<http::string_body> parser;
  parser.header_limit(16 * 1024);
  parser.body_limit(1 << 20);
  parser.eager(false);
  boost::beast::error_code ec;
  std::size_t used = parser.put(boost::asio::buffer(bytes), ec);
  if (ec == http::error::need_more) return 0;
  if (ec) return 0;  // the session answers 400/413/431 itself, without the router
  if (parser.is_header_done() &&
      boost::beast::iequals(parser.get()[http::field::expect], "100-continue")) {
    if (auto denied = world.router->Preauthorize(server::RequestOf(parser.get(), false))) {
      CheckAnswer(*denied);
      return 0;
    }
  }
  parser.eager(true);
  while (!parser.is_done() && used < bytes.size()) {
    const std::size_t n =
        parser.put(boost::asio::buffer(bytes.data() + used, bytes.size() - used), ec);
    if (ec) return 0;
    used += n;
    if (n == 0) break;
  }
  if (!parser.is_done()) {
    parser.put_eof(ec);
    if (ec || !parser.is_done()) return 0;
  }
  auto req = parser.release();
  const server::HttpRequest request = server::RequestOf(req, true);
  const server::HttpResponse response = world.router->Route(request);
  CheckAnswer(response);
  if (response.upgrade_driver) server::HandshakeProblem(req);
  return 0;
}
