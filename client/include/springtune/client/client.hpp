// The C++ client of springtuned's HTTP API (server/API.md): one typed call per endpoint, each
// answering an Outcome (outcome.hpp) instead of throwing. Synchronous and plain http:// only
// (HTTP/1.1 over TCP with Boost.Beast, no TLS; see base_url.hpp): a call returns when the
// answer is in, or when the request timeout (30 s by default) is up. One keep-alive connection
// is reused from call to call and opened again when the server has closed it; a request that
// found its reused connection closed before any answer came is sent once more on a new one
// when that cannot run it twice (GET and DELETE, and a POST with an Idempotency-Key).
// Watch follows a job's event stream as it comes: it has no overall deadline, only an idle
// timeout (60 s; the server sends a keep-alive comment every 15 s). A Client is not
// thread-safe: one per thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "springtune/client/base_url.hpp"
#include "springtune/client/outcome.hpp"

namespace springtune::client {

struct ClientOptions {
  std::string server = "http://127.0.0.1:8080";          // http://HOST:PORT
  std::string token;                                     // sent as `Authorization: Bearer TOKEN`
  std::chrono::milliseconds request_timeout{30'000};     // every call but Watch
  std::chrono::milliseconds watch_idle_timeout{60'000};  // Watch: the longest silence
  // A result document carries sampled trajectories; its size grows with output.samples.
  std::uint64_t max_response_bytes = std::uint64_t{256} << 20;
  std::string user_agent = "springtune-client";

  // What is wrong (a kBadUrl or kInvalidArgument error), or nothing.
  std::optional<ClientError> Validate() const;
};

// `{"id", "status"}`: the answer of POST /v1/jobs and of DELETE /v1/jobs/{id}.
struct JobRef {
  std::string id;
  std::string status;
  nlohmann::json document;  // the whole answer, with any field the server adds
};

struct JobSummary {
  std::string id;
  std::string status;
  std::int64_t created_ms = 0;
};

// A page of GET /v1/jobs, newest first.
struct JobPage {
  std::vector<JobSummary> jobs;
  std::string next;  // pass as `before` for the next page; empty on the last page
  nlohmann::json document;
};

// Where a job stands, from its job document (Client::Result).
struct JobResult {
  std::string status;       // queued, running, succeeded, failed or cancelled
  nlohmann::json result;    // the result document when succeeded, else null
  nlohmann::json error;     // {"code", "message", "path"} when failed, else null
  nlohmann::json document;  // the whole job document
  bool finished() const;
};

// GET /healthz: 200 {"status": "ok", ...} or 503 {"status": "draining"}; both are answers.
struct HealthReport {
  int http_status = 0;
  std::string status;  // "ok", "draining", ...
  nlohmann::json document;
  bool ok() const { return http_status == 200; }
};

// How a Watch ended without an error.
struct WatchSummary {
  std::string status;      // the status of the last `state` event; empty if none came
  std::size_t events = 0;  // events handed to the callback
  bool stopped = false;    // the callback returned false (the connection was dropped)
  // The stream reached a final state; false when it ended early (the server stopped, say):
  // watching again starts with the job's current state, so a caller may simply retry.
  bool finished() const;
};

// One event of the stream: its name ("state", "progress") and its data as JSON (data that is
// not JSON comes as a JSON string holding the raw text). Return false to stop watching.
using WatchHandler = std::function<bool(const std::string& event, const nlohmann::json& data)>;

// queued and running are not final; succeeded, failed and cancelled are.
bool IsFinalStatus(std::string_view status);

class Client {
 public:
  // Validates the options; no connection is opened before the first call.
  static Outcome<Client> Create(ClientOptions options);

  Client(Client&&) noexcept;
  Client& operator=(Client&&) noexcept;
  ~Client();

  // POST /v1/jobs with the task text as it is (the server validates it: 400 with the error
  // document of `springtune solve`). An empty key sends no Idempotency-Key header.
  Outcome<JobRef> Submit(std::string_view task_json, std::string_view idempotency_key = {});
  // GET /v1/jobs/{id}: the job document.
  Outcome<nlohmann::json> GetJob(std::string_view id);
  // GET /v1/jobs/{id}, taken apart: a failed or unfinished job is a value, not an error.
  Outcome<JobResult> Result(std::string_view id);
  // DELETE /v1/jobs/{id}: 409 `conflict` when the job is final already.
  Outcome<JobRef> Cancel(std::string_view id);
  // GET /v1/jobs?limit=N&before=ID; limit 0 and an empty `before` leave them out (the server's
  // default page of 50, from the newest).
  Outcome<JobPage> List(int limit = 0, std::string_view before = {});
  Outcome<HealthReport> Health();
  // GET /metrics: the Prometheus text.
  Outcome<std::string> Metrics();
  // GET /v1/openapi.json.
  Outcome<nlohmann::json> OpenApi();
  // Arm drivers (issue 5). POST /v1/jobs/{id}/dispatch: {"execution", "status": "dispatched"};
  // 409 when the job has not succeeded or the driver is busy, 404 for an unknown driver.
  Outcome<nlohmann::json> Dispatch(std::string_view job, std::string_view driver, int cycles);
  // The same with the springs to run ("optimal", "rigid", "stiffness_min", "stiffness_max",
  // "catalogue", or an array of them; null: the daemon's default, the optimal ones).
  Outcome<nlohmann::json> Dispatch(std::string_view job, std::string_view driver, int cycles,
                                   const nlohmann::json& springs);
  // GET /v1/jobs/{id}/task: the task document as submitted, byte for byte.
  Outcome<std::string> GetTask(std::string_view id);
  // GET /v1/jobs/{id}/executions: {"job", "executions": [...]}, newest first.
  Outcome<nlohmann::json> Executions(std::string_view job);
  // GET /v1/executions/{id}: the execution document (status, reason, report).
  Outcome<nlohmann::json> GetExecution(std::string_view id);
  // GET /v1/executions/{id}/telemetry: {"t", "q", "theta", "current"}.
  Outcome<nlohmann::json> Telemetry(std::string_view execution);
  // GET /v1/drivers: the connected drivers.
  Outcome<nlohmann::json> Drivers();
  // GET /v1/jobs/{id}/events: calls `on_event` per event as the events arrive, until the
  // stream ends or `on_event` returns false. A 404 and the like are errors; so is silence
  // beyond watch_idle_timeout (kTimeout).
  Outcome<WatchSummary> Watch(std::string_view id, const WatchHandler& on_event);
  // GET /v1/events: every job's `state` events (after one `ready`), until `on_event` returns
  // false; the stream itself never ends. Silence beyond watch_idle_timeout is kTimeout.
  Outcome<WatchSummary> WatchAll(const WatchHandler& on_event);

  const BaseUrl& server() const;

 private:
  Outcome<WatchSummary> Follow(const std::string& target, const WatchHandler& on_event);
  class Impl;
  explicit Client(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace springtune::client
