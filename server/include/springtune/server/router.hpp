// The daemon's pure router (style.md: Beast's examples, userver's thin handlers): an HTTP
// request in, a response out, no sockets, so that every call of contract.md is unit-tested
// here and the session only adapts Beast to it. Errors map to HTTP status in exactly one place
// (error_status.hpp, through ErrorResponse), always as the contract's error document; a store
// that fails (a full disk, its database gone) is 503 `store_failing` whatever the call.
// Authorisation: bearer tokens with roles from a token file (`TOKEN ROLE[,ROLE...]` a line, `#`
// comments), compared in constant time; with no token table the daemon runs open (the listener
// only binds loopback then).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "springtune/proto/error.hpp"
#include "springtune/server/driver_hub.hpp"
#include "springtune/server/error_status.hpp"
#include "springtune/server/job_document_cache.hpp"
#include "springtune/server/job_store.hpp"
#include "springtune/server/static_assets.hpp"
#include "springtune/server/store_health.hpp"

namespace springtune::server {

struct HttpRequest {
  std::string method;                          // "GET", "POST", ...
  std::string target;                          // path and query, e.g. "/v1/jobs?limit=10"
  std::map<std::string, std::string> headers;  // lower-case names
  std::string body;
};

struct HttpResponse {
  int status = 200;
  std::string body;  // JSON, unless content_type says otherwise
  // Set instead of `body` for a body shared with a cache (a job document): the session writes
  // these bytes as they are, without a copy.
  std::shared_ptr<const std::string> shared_body;
  std::string content_type = "application/json";
  std::vector<std::pair<std::string, std::string>> headers;
  // Set for GET /v1/jobs/{id}/events once authorised and found: the session turns the
  // connection into that job's Server-Sent Events stream (status, body and type unused).
  std::string stream_job;
  // Set for an authorised GET /v1/drivers/connect upgrade: the session hands the connection
  // to a driver WebSocket session (DriverHub).
  bool upgrade_driver = false;
  // Set for an authorised GET /v1/events: the session turns the connection into the stream of
  // every job's state changes (the dashboard's live list).
  bool stream_all = false;

  const std::string& Body() const { return shared_body ? *shared_body : body; }
};

enum class Role { kSubmit, kRead, kDriver, kAdmin };

// Token → roles. Parse errors name the line.
class TokenTable {
 public:
  static std::optional<TokenTable> Parse(const std::string& text, std::string* error);
  // The roles of a presented token, compared against every entry in constant time per entry.
  std::set<Role> RolesOf(const std::string& token) const;
  std::size_t size() const { return entries_.size(); }

 private:
  std::vector<std::pair<std::string, std::set<Role>>> entries_;
};

// What the router tells the rest of the daemon, and asks of it. Any may be left empty.
struct RouterHooks {
  std::function<void(const std::string& id)> submitted;  // a new job was queued
  std::function<void(const std::string& id)> cancelled;  // the store cancelled a job
  std::function<std::string()> metrics;                  // the Prometheus exposition
  std::function<int()> workers;                          // the worker pool's size
  std::function<StoreHealth::State()> store_health;      // whether the store takes writes
};

struct RouterConfig {
  std::size_t max_queued = 10000;    // 429 beyond
  int retry_after_s = 5;             // the Retry-After of a 429
  std::optional<TokenTable> tokens;  // none: open (loopback only)
  RouterHooks hooks;
  DriverHub* drivers = nullptr;  // none: the driver calls answer 503
  // The dashboard's files, served at / and /assets/ without a token; none: 404 saying so.
  const StaticAssets* dashboard = nullptr;
  // The encoded documents of finished jobs (issue 17); none: every GET reads the store.
  JobDocumentCache* cache = nullptr;
};

class Router {
 public:
  Router(JobStore& store, RouterConfig config);
  // Thread-safe. HEAD is routed as GET; the session leaves the body out (its length stays).
  HttpResponse Route(const HttpRequest& request);
  // The data of an SSE `state` event with the job's stored state; nothing for an unknown job.
  std::optional<std::string> StateEventOf(const std::string& id);
  // What a job's event stream can learn from the store alone: its status, that status as a
  // `state` event's data, and its last stored progress ("{}" before any). A stream polls it,
  // so that a job solved by another daemon on a shared store (PostgreSQL) is followed too.
  struct StoredJob {
    std::string status;
    std::string state_event;
    std::string progress;
  };
  std::optional<StoredJob> StoredJobOf(const std::string& id);
  // For `Expect: 100-continue`: the 401/403 the request's headers alone earn (its body is not
  // read yet), or nothing when it may send its body. Route checks again.
  std::optional<HttpResponse> Preauthorize(const HttpRequest& request) const;
  // While draining (SIGTERM) the daemon takes no new jobs: /healthz and POST answer 503.
  void SetDraining(bool draining) { draining_ = draining; }

 private:
  // Route without the answer to a failing store.
  HttpResponse RouteOrHead(const HttpRequest& request);
  // `verb` names the request's method in a 405 (HEAD routes as GET but is shown as HEAD).
  HttpResponse RouteAs(const HttpRequest& request, const std::string& verb);

  // The route table (router.cpp): each row a method on a path pattern (route_pattern.hpp), who
  // may call it, and the function that answers.
  struct Call {
    const HttpRequest& request;
    const std::string& path;
    const std::map<std::string, std::string>& query;
    const std::string& id;  // what the pattern's {id} matched, if it has one
  };
  enum class Access {
    kOpen,    // no token
    kRead,    // role read, checked after the method
    kDriver,  // role driver, checked after the method
    kJobs,    // role read for GET, submit otherwise, checked before the method
  };
  struct RouteEntry {
    const char* method;  // GET also answers HEAD
    const char* pattern;
    Access access;
    bool needs_drivers;  // 503 on a daemon without a driver hub, once authorised
    HttpResponse (*answer)(Router& router, const Call& call);
  };
  static const std::vector<RouteEntry>& Routes();
  HttpResponse SubmitJob(const HttpRequest& request);
  HttpResponse GetJob(const std::string& id, const HttpRequest& request);
  HttpResponse CancelJob(const std::string& id);
  HttpResponse ListJobs(const std::map<std::string, std::string>& query);
  HttpResponse Health();
  HttpResponse DispatchJob(const std::string& id, const HttpRequest& request);
  HttpResponse GetExecution(const std::string& id, bool telemetry);
  HttpResponse GetTask(const std::string& id);
  HttpResponse ListExecutions(const std::string& id);
  HttpResponse WhoAmI(const HttpRequest& request) const;
  HttpResponse ServeAsset(const HttpRequest& request, const std::string& path) const;
  // 401/403 as an error response, or nothing when the request may go on.
  std::optional<HttpResponse> Authorize(const HttpRequest& request, const std::string& path,
                                        Role needed) const;

  JobStore& store_;
  RouterConfig config_;
  std::atomic<bool> draining_{false};
};

// The contract's error document, with the status error_status.hpp gives its code.
HttpResponse ErrorResponse(ErrorCode code, const std::string& message,
                           const std::string& path = "");
// A reader's error (ParseTask, ReadDispatchRequest, ...): its code through the same table. A
// code the table lacks is a bug of the daemon's, answered 500 `internal` naming that code.
HttpResponse ErrorResponse(const proto::Error& error);

}  // namespace springtune::server
