// The pure router (router.hpp).
#include "springtune/server/router.hpp"

#include <cctype>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "route_pattern.hpp"
#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/error.hpp"
#include "springtune/proto/openapi.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/server/encoded_document.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;

const char* ToString(Role role) {
  switch (role) {
    case Role::kSubmit:
      return "submit";
    case Role::kRead:
      return "read";
    case Role::kDriver:
      return "driver";
    case Role::kAdmin:
      return "admin";
  }
  return "read";
}

std::optional<Role> RoleFromString(const std::string& s) {
  if (s == "submit") return Role::kSubmit;
  if (s == "read") return Role::kRead;
  if (s == "driver") return Role::kDriver;
  if (s == "admin") return Role::kAdmin;
  return std::nullopt;
}

// Equal-length comparison whose time does not depend on where the strings differ.
bool ConstantTimeEquals(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  const std::size_t n = std::max(a.size(), b.size());
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char x = i < a.size() ? static_cast<unsigned char>(a[i]) : 0;
    const unsigned char y = i < b.size() ? static_cast<unsigned char>(b[i]) : 0;
    diff |= static_cast<unsigned char>(x ^ y);
  }
  return diff == 0;
}

HttpResponse Json(int status, const json& body) {
  HttpResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, json::error_handler_t::replace);
  return r;
}

// `text` as a JSON string, escaped as nlohmann::json escapes (the text is valid UTF-8: it was
// read out of a document the daemon validated).
void AppendJsonString(std::string& out, const std::string& text) {
  out += '"';
  std::size_t plain = 0;  // start of the run of characters that need no escape
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c != '"' && c != '\\') continue;
    out.append(text, plain, i - plain);
    plain = i + 1;
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\b':
        out += "\\b";
        break;
      case '\f':
        out += "\\f";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default: {
        char escaped[8];
        std::snprintf(escaped, sizeof escaped, "\\u%04x", static_cast<unsigned>(c));
        out += escaped;
      }
    }
  }
  out.append(text, plain, std::string::npos);
  out += '"';
}

json ErrorOf(const JobRecord& job) {
  const json error = json::parse(job.error, nullptr, false);
  return error.is_object() && error.contains("error") ? error["error"] : error;
}

// The job document as text. The stored progress and result are JSON text written by the
// daemon itself, so they are spliced in as they are: a result of a few hundred samples would
// otherwise be parsed and printed again on every poll.
std::string JobDocumentText(const JobRecord& job) {
  json doc = {{"id", job.id},
              {"status", ToString(job.state)},
              {"created_ms", job.created_ms},
              {"attempts", job.attempts}};
  if (job.started_ms) doc["started_ms"] = job.started_ms;
  if (job.finished_ms) doc["finished_ms"] = job.finished_ms;
  if (job.state == JobState::kFailed) doc["error"] = ErrorOf(job);
  // The task document as submitted is one GET away (it may carry a large URDF).
  doc["task_url"] = "/v1/jobs/" + job.id + "/task";
  std::string text = doc.dump(-1, ' ', false, json::error_handler_t::replace);
  text.pop_back();  // the closing brace
  text += ",\"progress\":";
  text += job.progress.empty() ? "{}" : job.progress;
  if (job.state == JobState::kSucceeded) {
    text += ",\"result\":";
    text += job.result.empty() ? "null" : job.result;
  }
  text += '}';
  return text;
}

json ExecutionDocument(const ExecutionRecord& e) {
  json doc = {{"id", e.id},
              {"job", e.job},
              {"driver", e.driver},
              {"status", ToString(e.state)},
              {"cycles", e.cycles},
              {"reason", e.reason},
              {"created_ms", e.created_ms},
              {"telemetry_samples", e.telemetry_samples}};
  if (e.finished_ms) doc["finished_ms"] = e.finished_ms;
  // The stored record holds the springs and predictions from the dispatch on, and the driver's
  // figures once it reported (records of older daemons: the report alone).
  json record = e.report.empty() ? json() : json::parse(e.report, nullptr, false);
  if (record.is_object() && record.contains("springs")) {
    doc["springs"] = record["springs"];
    record.erase("springs");
  } else {
    doc["springs"] = {{"set", "optimal"}};
  }
  if (record.is_object() && record.contains("predicted")) doc["predicted"] = record["predicted"];
  doc["report"] = record.is_object() && record.contains("measured") ? record : json();
  return doc;
}

// A query component with its %XX escapes and `+` (a space in form encoding) decoded; a `%` not
// followed by two hex digits is kept as it is, so the value stays what was sent.
std::string PercentDecoded(const std::string& text) {
  auto hex = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out += ' ';
    } else if (text[i] == '%' && i + 2 < text.size() && hex(text[i + 1]) >= 0 &&
               hex(text[i + 2]) >= 0) {
      out += static_cast<char>(hex(text[i + 1]) * 16 + hex(text[i + 2]));
      i += 2;
    } else {
      out += text[i];
    }
  }
  return out;
}

// "/v1/jobs?limit=5&before=x" -> ("/v1/jobs", {limit: 5, before: x}), names and values
// percent-decoded.
std::pair<std::string, std::map<std::string, std::string>> SplitTarget(const std::string& t) {
  const std::size_t q = t.find('?');
  std::map<std::string, std::string> query;
  if (q != std::string::npos) {
    std::stringstream rest(t.substr(q + 1));
    std::string pair;
    while (std::getline(rest, pair, '&')) {
      const std::size_t eq = pair.find('=');
      query[PercentDecoded(pair.substr(0, eq))] =
          eq == std::string::npos ? "" : PercentDecoded(pair.substr(eq + 1));
    }
  }
  return {t.substr(0, q), query};
}

// The token of an `Authorization: Bearer TOKEN` header; the scheme is case-insensitive
// (RFC 9110 §11.1). Nothing when the header is missing or of another scheme.
std::optional<std::string> BearerToken(const HttpRequest& request) {
  const auto auth = request.headers.find("authorization");
  if (auth == request.headers.end()) return std::nullopt;
  const std::string& value = auth->second;
  const std::string scheme = "bearer";
  if (value.size() <= scheme.size() || value[scheme.size()] != ' ') return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(value[i])) != scheme[i]) return std::nullopt;
  }
  const std::size_t start = value.find_first_not_of(' ', scheme.size());
  if (start == std::string::npos) return std::nullopt;
  return value.substr(start);
}

// A retried submit gets the same answer: the same job, in its current state.
HttpResponse Accepted(const JobRecord& job) {
  HttpResponse r = Json(202, {{"id", job.id}, {"status", ToString(job.state)}});
  r.headers.emplace_back("Location", "/v1/jobs/" + job.id);
  return r;
}

Role RequiredRole(const std::string& method) {
  return method == "GET" ? Role::kRead : Role::kSubmit;
}

// The answer with an encoded document: gzip when the client takes it, 304 when its copy is the
// one it names. Either way one of the document's buffers, shared, not copied.
bool WantsGzip(const EncodedDocument& doc, const HttpRequest& request) {
  if (!doc.compressible()) return false;
  const auto accept = request.headers.find("accept-encoding");
  return accept != request.headers.end() && AcceptsGzip(accept->second);
}

// `doc` must have its gzip form when WantsGzip.
HttpResponse EncodedResponse(const EncodedDocument& doc, const HttpRequest& request) {
  HttpResponse r;
  const bool gzip = WantsGzip(doc, request);
  const std::string& etag = gzip ? doc.gzip_etag : doc.etag;
  r.headers.emplace_back("ETag", etag);
  r.headers.emplace_back("Cache-Control", "no-cache");
  if (doc.compressible()) r.headers.emplace_back("Vary", "Accept-Encoding");
  const auto match = request.headers.find("if-none-match");
  if (match != request.headers.end() && NoneMatchHits(match->second, etag)) {
    r.status = 304;
    r.content_type.clear();
    return r;
  }
  if (gzip) r.headers.emplace_back("Content-Encoding", "gzip");
  r.shared_body = gzip ? doc.gzip : doc.body;
  return r;
}

}  // namespace

std::optional<TokenTable> TokenTable::Parse(const std::string& text, std::string* error) {
  TokenTable table;
  std::stringstream in(text);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::stringstream fields(line);
    std::string token, roles, extra;
    if (!(fields >> token)) continue;  // blank or comment
    if (!(fields >> roles) || (fields >> extra)) {
      *error = "line " + std::to_string(number) + ": expected `TOKEN ROLE[,ROLE...]`";
      return std::nullopt;
    }
    std::set<Role> set;
    std::stringstream list(roles);
    std::string name;
    while (std::getline(list, name, ',')) {
      const auto role = RoleFromString(name);
      if (!role) {
        *error = "line " + std::to_string(number) + ": unknown role \"" + name +
                 "\" (roles: submit, read, driver, admin)";
        return std::nullopt;
      }
      set.insert(*role);
    }
    table.entries_.emplace_back(token, set);
  }
  return table;
}

std::set<Role> TokenTable::RolesOf(const std::string& token) const {
  std::set<Role> roles;
  for (const auto& [known, granted] : entries_) {
    if (ConstantTimeEquals(known, token)) roles = granted;  // no early exit
  }
  return roles;
}

HttpResponse ErrorResponse(ErrorCode code, const std::string& message, const std::string& path) {
  return Json(HttpStatusOf(code), proto::ErrorDocument({std::string(NameOf(code)), message, path}));
}

HttpResponse ErrorResponse(const proto::Error& error) {
  const std::optional<ErrorCode> code = ErrorCodeNamed(error.code);
  if (!code) {
    return ErrorResponse(
        ErrorCode::kInternal,
        "an error of code \"" + error.code + "\", which has no HTTP status: " + error.message,
        error.path);
  }
  return Json(HttpStatusOf(*code), proto::ErrorDocument(error));
}

Router::Router(JobStore& store, RouterConfig config) : store_(store), config_(std::move(config)) {}

std::optional<HttpResponse> Router::Authorize(const HttpRequest& request, const std::string& path,
                                              Role needed) const {
  if (!config_.tokens) return std::nullopt;
  const std::optional<std::string> token = BearerToken(request);
  if (!token) {
    HttpResponse r = ErrorResponse(ErrorCode::kUnauthorized, "a bearer token is required");
    r.headers.emplace_back("WWW-Authenticate", "Bearer");
    return r;
  }
  const std::set<Role> roles = config_.tokens->RolesOf(*token);
  if (roles.empty()) {
    HttpResponse r = ErrorResponse(ErrorCode::kUnauthorized, "unknown token");
    r.headers.emplace_back("WWW-Authenticate", "Bearer error=\"invalid_token\"");
    return r;
  }
  const bool allowed = roles.count(Role::kAdmin) || roles.count(needed) ||
                       (needed == Role::kRead && roles.count(Role::kSubmit));
  if (!allowed) {
    return ErrorResponse(ErrorCode::kForbidden,
                         "this token may not " + request.method + " " + path);
  }
  return std::nullopt;
}

std::optional<HttpResponse> Router::Preauthorize(const HttpRequest& request) const {
  const std::string path = SplitTarget(request.target).first;
  // The open paths, as in Route.
  if (path == "/healthz" || path == "/v1/openapi.json" || path == "/" || path == "/index.html" ||
      path.rfind("/assets/", 0) == 0 || path == "/v1/whoami") {
    return std::nullopt;
  }
  const Role needed = path == "/v1/drivers/connect" ? Role::kDriver : RequiredRole(request.method);
  return Authorize(request, path, needed);
}

HttpResponse Router::Route(const HttpRequest& request) {
  try {
    return RouteOrHead(request);
  } catch (const StoreFailure& e) {
    // The daemon is sound and its store is not: what /healthz says too, and a retry may work.
    HttpResponse r =
        ErrorResponse(ErrorCode::kStoreFailing,
                      std::string("the store cannot serve this now (") + e.what() + ")");
    r.headers.emplace_back("Retry-After", std::to_string(config_.retry_after_s));
    return r;
  }
}

HttpResponse Router::RouteOrHead(const HttpRequest& request) {
  if (request.method != "HEAD") return RouteAs(request, request.method);
  HttpRequest get = request;
  get.method = "GET";
  HttpResponse r = RouteAs(get, request.method);
  if (!r.stream_job.empty() || r.stream_all || r.upgrade_driver) {
    // A stream's head: its status and type, and no stream behind it.
    HttpResponse head;
    head.content_type = r.upgrade_driver ? "" : "text/event-stream";
    head.headers.emplace_back("Cache-Control", "no-cache");
    return head;
  }
  return r;
}

const std::vector<Router::RouteEntry>& Router::Routes() {
  // The first row whose pattern matches a path names the route; the rows of that pattern give
  // its methods (and a 405's Allow, in their order). Open to all: a load balancer's probe, the
  // API description and the dashboard's files (they hold no data; the page asks for a token).
  static const std::vector<RouteEntry> routes = {
      {"GET", "/healthz", Access::kOpen, false, [](Router& r, const Call&) { return r.Health(); }},
      {"GET", "/v1/openapi.json", Access::kOpen, false,
       [](Router&, const Call&) {
         HttpResponse response;
         response.body = proto::OpenApiDocument();
         return response;
       }},
      {"GET", "/", Access::kOpen, false,
       [](Router& r, const Call& c) { return r.ServeAsset(c.request, c.path); }},
      {"GET", "/index.html", Access::kOpen, false,
       [](Router& r, const Call& c) { return r.ServeAsset(c.request, c.path); }},
      {"GET", "/assets/*", Access::kOpen, false,
       [](Router& r, const Call& c) { return r.ServeAsset(c.request, c.path); }},
      // Any known token may ask whoami (WhoAmI checks it).
      {"GET", "/v1/whoami", Access::kOpen, false,
       [](Router& r, const Call& c) { return r.WhoAmI(c.request); }},
      {"GET", "/v1/events", Access::kRead, false,
       [](Router&, const Call&) {
         HttpResponse response;
         response.stream_all = true;
         return response;
       }},
      {"GET", "/metrics", Access::kRead, false,
       [](Router& r, const Call&) {
         HttpResponse response;
         response.content_type = "text/plain; version=0.0.4";
         response.body = r.config_.hooks.metrics ? r.config_.hooks.metrics() : "";
         return response;
       }},
      // Arm drivers and their executions (issue 5).
      {"GET", "/v1/drivers", Access::kRead, true,
       [](Router& r, const Call&) { return Json(200, r.config_.drivers->List()); }},
      {"GET", "/v1/drivers/connect", Access::kDriver, true,
       [](Router&, const Call& c) {
         const auto upgrade = c.request.headers.find("upgrade");
         if (upgrade == c.request.headers.end() ||
             upgrade->second.find("ebsocket") == std::string::npos) {
           HttpResponse response =
               ErrorResponse(ErrorCode::kUpgradeRequired,
                             "arm drivers connect here over WebSocket (proto/DRIVERS.md)");
           response.headers.emplace_back("Upgrade", "websocket");
           return response;
         }
         HttpResponse response;
         response.upgrade_driver = true;
         return response;
       }},
      {"GET", "/v1/executions/{id}", Access::kRead, true,
       [](Router& r, const Call& c) { return r.GetExecution(c.id, false); }},
      {"GET", "/v1/executions/{id}/telemetry", Access::kRead, true,
       [](Router& r, const Call& c) { return r.GetExecution(c.id, true); }},
      // Any other path under /v1/executions/: unknown, once the caller may read executions.
      {"GET", "/v1/executions/*", Access::kRead, true,
       [](Router&, const Call& c) {
         return ErrorResponse(ErrorCode::kNotFound, "no such resource: " + c.path);
       }},
      // Jobs.
      {"GET", "/v1/jobs", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.ListJobs(c.query); }},
      {"POST", "/v1/jobs", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.SubmitJob(c.request); }},
      {"POST", "/v1/jobs/{id}/dispatch", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.DispatchJob(c.id, c.request); }},
      {"GET", "/v1/jobs/{id}/task", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.GetTask(c.id); }},
      {"GET", "/v1/jobs/{id}/executions", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.ListExecutions(c.id); }},
      {"GET", "/v1/jobs/{id}/events", Access::kJobs, false,
       [](Router& r, const Call& c) {
         if (!r.store_.Get(c.id)) return ErrorResponse(ErrorCode::kNotFound, "no job " + c.id);
         HttpResponse response;
         response.stream_job = c.id;
         return response;
       }},
      {"GET", "/v1/jobs/{id}", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.GetJob(c.id, c.request); }},
      {"DELETE", "/v1/jobs/{id}", Access::kJobs, false,
       [](Router& r, const Call& c) { return r.CancelJob(c.id); }},
  };
  return routes;
}

HttpResponse Router::RouteAs(const HttpRequest& request, const std::string& verb) {
  const auto split = SplitTarget(request.target);
  const std::string& path = split.first;
  std::string id;
  const RouteEntry* route = nullptr;
  for (const RouteEntry& entry : Routes()) {
    if (MatchesPattern(entry.pattern, path, &id)) {
      route = &entry;
      break;
    }
  }
  if (route == nullptr) return ErrorResponse(ErrorCode::kNotFound, "no such resource: " + path);
  const std::string pattern = route->pattern;
  // A job's caller is authorised before its method is looked at.
  if (route->access == Access::kJobs) {
    if (auto denied = Authorize(request, path, RequiredRole(request.method))) return *denied;
  }
  const RouteEntry* answer = nullptr;
  std::string allow;
  for (const RouteEntry& entry : Routes()) {
    if (entry.pattern != pattern) continue;
    if (entry.method == request.method) answer = &entry;
    allow += (allow.empty() ? "" : ", ") + std::string(entry.method);
    if (std::string(entry.method) == "GET") allow += ", HEAD";
  }
  if (answer == nullptr) {
    HttpResponse r =
        ErrorResponse(ErrorCode::kMethodNotAllowed, verb + " is not allowed on " + path);
    r.headers.emplace_back("Allow", allow);
    return r;
  }
  if (answer->access == Access::kRead || answer->access == Access::kDriver) {
    const Role needed = answer->access == Access::kRead ? Role::kRead : Role::kDriver;
    if (auto denied = Authorize(request, path, needed)) return *denied;
  }
  if (answer->needs_drivers && config_.drivers == nullptr) {
    return ErrorResponse(ErrorCode::kUnavailable, "this daemon takes no arm drivers");
  }
  return answer->answer(*this, Call{request, path, split.second, id});
}

HttpResponse Router::DispatchJob(const std::string& id, const HttpRequest& request) {
  if (config_.drivers == nullptr) {
    return ErrorResponse(ErrorCode::kUnavailable, "this daemon takes no arm drivers");
  }
  const auto body = proto::driver::ReadDispatchRequest(request.body);
  if (!body.ok()) return ErrorResponse(*body.error);
  const auto job = store_.Get(id);
  if (!job) return ErrorResponse(ErrorCode::kNotFound, "no job " + id);
  if (job->state != JobState::kSucceeded) {
    return ErrorResponse(ErrorCode::kConflict,
                         "job " + id + " is " + ToString(job->state) +
                             ": only a succeeded job has a motor reference to run");
  }
  const DispatchOutcome out = config_.drivers->Dispatch(
      *job, body.message->driver, body.message->cycles, body.message->springs);
  switch (out.result) {
    case DispatchResult::kDispatched:
      break;
    case DispatchResult::kInvalidSprings:
      return ErrorResponse(*out.springs_error);
    case DispatchResult::kNotDispatchable:
      return ErrorResponse(ErrorCode::kNotDispatchable, out.message);
    case DispatchResult::kUnknownDriver:
      return ErrorResponse(ErrorCode::kNotFound, out.message);
    case DispatchResult::kModelDiffers:
      return ErrorResponse(ErrorCode::kModel, out.message);
    case DispatchResult::kBusy:
      return ErrorResponse(ErrorCode::kBusy, out.message);
  }
  HttpResponse r = Json(202, {{"execution", out.execution}, {"status", "dispatched"}});
  r.headers.emplace_back("Location", "/v1/executions/" + out.execution);
  return r;
}

HttpResponse Router::GetExecution(const std::string& id, bool telemetry) {
  const auto e = store_.GetExecution(id);
  if (!e) return ErrorResponse(ErrorCode::kNotFound, "no execution " + id);
  if (telemetry) {
    // The stored batches joined into one series per signal.
    constexpr const char* kSeries[] = {"q", "theta", "current", "q_d", "theta_d", "tau_d", "tau"};
    json merged = {{"execution", id}, {"t", json::array()}};
    for (const char* key : kSeries) merged[key] = json::array();
    for (const std::string& text : store_.Telemetry(id)) {
      const json batch = json::parse(text, nullptr, false);
      if (!batch.is_object()) continue;
      for (const auto& v : batch.value("t", json::array())) merged["t"].push_back(v);
      for (const char* key : kSeries) {
        json& series = merged[key];
        const json joints = batch.value(key, json::array());
        for (std::size_t j = 0; j < joints.size(); ++j) {
          if (series.size() <= j) series.push_back(json::array());
          for (const auto& v : joints[j]) series[j].push_back(v);
        }
      }
    }
    return Json(200, merged);
  }
  return Json(200, ExecutionDocument(*e));
}

HttpResponse Router::GetTask(const std::string& id) {
  const auto job = store_.Get(id);
  if (!job) return ErrorResponse(ErrorCode::kNotFound, "no job " + id);
  HttpResponse r;
  r.body = job->task;  // byte for byte as submitted
  return r;
}

HttpResponse Router::ListExecutions(const std::string& id) {
  if (!store_.Get(id)) return ErrorResponse(ErrorCode::kNotFound, "no job " + id);
  std::vector<ExecutionRecord> list = store_.ExecutionsOf(id);
  json executions = json::array();
  for (auto it = list.rbegin(); it != list.rend(); ++it) {
    executions.push_back(ExecutionDocument(*it));
  }
  return Json(200, {{"job", id}, {"executions", executions}});
}

std::optional<std::string> Router::StateEventOf(const std::string& id) {
  const auto stored = StoredJobOf(id);
  if (!stored) return std::nullopt;
  return stored->state_event;
}

std::optional<Router::StoredJob> Router::StoredJobOf(const std::string& id) {
  const auto job = store_.Get(id);
  if (!job) return std::nullopt;
  json data = {{"id", id}, {"status", ToString(job->state)}};
  if (job->state == JobState::kFailed) data["error"] = ErrorOf(*job);
  return StoredJob{ToString(job->state), data.dump(-1, ' ', false, json::error_handler_t::replace),
                   job->progress.empty() ? "{}" : job->progress};
}

HttpResponse Router::WhoAmI(const HttpRequest& request) const {
  if (!config_.tokens) return Json(200, {{"auth", false}, {"roles", {"admin"}}});
  // Any known token may ask, whatever its roles: Authorize for kAdmin would 403 the others.
  const std::optional<std::string> token = BearerToken(request);
  const std::set<Role> roles = token ? config_.tokens->RolesOf(*token) : std::set<Role>{};
  if (roles.empty()) {
    if (auto denied = Authorize(request, "/v1/whoami", Role::kRead)) return *denied;
  }
  json names = json::array();
  for (const Role role : roles) names.push_back(ToString(role));
  return Json(200, {{"auth", true}, {"roles", names}});
}

HttpResponse Router::ServeAsset(const HttpRequest& request, const std::string& path) const {
  if (config_.dashboard == nullptr) {
    return ErrorResponse(ErrorCode::kNotFound,
                         "this daemon serves no dashboard: build it (scripts/setup.sh installs "
                         "its npm packages) or pass --dashboard DIR");
  }
  const StaticAsset* asset = config_.dashboard->Find(path == "/" ? "/index.html" : path);
  if (asset == nullptr) return ErrorResponse(ErrorCode::kNotFound, "no such file: " + path);
  HttpResponse r;
  // Revalidated on every load (the names carry no hash), answered 304 when unchanged.
  r.headers.emplace_back("ETag", asset->etag);
  r.headers.emplace_back("Cache-Control", "no-cache");
  r.headers.emplace_back("X-Content-Type-Options", "nosniff");
  if (asset->content_type.rfind("text/html", 0) == 0) {
    r.headers.emplace_back("Content-Security-Policy",
                           "default-src 'self'; img-src 'self' data: blob:; "
                           "style-src 'self' 'unsafe-inline'; frame-ancestors 'none'");
    r.headers.emplace_back("Referrer-Policy", "no-referrer");
  }
  const auto match = request.headers.find("if-none-match");
  if (match != request.headers.end() && match->second == asset->etag) {
    r.status = 304;
    r.content_type.clear();
    return r;
  }
  r.content_type = asset->content_type;
  r.body = asset->body;
  return r;
}

HttpResponse Router::Health() {
  if (draining_) return Json(503, {{"status", "draining"}});
  // A store that refuses writes takes no work (its reads may still succeed).
  StoreHealth::State store =
      config_.hooks.store_health ? config_.hooks.store_health() : StoreHealth::State{};
  int queued = 0;
  if (store.ok) {
    // A store that cannot even be read (its database is down) is failing too, not a 500.
    try {
      queued = store_.Count(JobState::kQueued);
    } catch (const std::exception& e) {
      store.ok = false;
      store.error = e.what();
      store.since_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                           std::chrono::system_clock::now().time_since_epoch())
                           .count();
    }
  }
  if (!store.ok) {
    return Json(
        503,
        {{"status", "store_failing"},
         {"store", {{"state", "failing"}, {"error", store.error}, {"since_ms", store.since_ms}}}});
  }
  return Json(200, {{"status", "ok"},
                    {"workers", config_.hooks.workers ? config_.hooks.workers() : 0},
                    {"queued", queued},
                    {"store", {{"state", "ok"}}}});
}

HttpResponse Router::SubmitJob(const HttpRequest& request) {
  // Validation first, with the same code and error documents as `springtune solve`: an
  // invalid task is answered 400 and nothing is stored.
  if (draining_) {
    HttpResponse r =
        ErrorResponse(ErrorCode::kUnavailable, "the daemon is shutting down and takes no new jobs");
    r.headers.emplace_back("Retry-After", std::to_string(config_.retry_after_s));
    return r;
  }
  const proto::ParsedTask parsed = proto::ParseTask(request.body);
  if (!parsed.ok()) return ErrorResponse(*parsed.error);
  const auto key = request.headers.find("idempotency-key");
  const std::string idempotency = key == request.headers.end() ? "" : key->second;
  // A retry finds its job even when the queue is full meanwhile; a fresh key is a new job and
  // waits its turn like any other.
  std::optional<JobRecord> earlier = store_.FindByIdempotencyKey(idempotency);
  if (!earlier) {
    if (static_cast<std::size_t>(store_.Count(JobState::kQueued)) >= config_.max_queued) {
      HttpResponse r = ErrorResponse(
          ErrorCode::kQueueFull,
          "the queue holds " + std::to_string(config_.max_queued) + " jobs; retry later");
      r.headers.emplace_back("Retry-After", std::to_string(config_.retry_after_s));
      return r;
    }
    SubmitOutcome out = store_.Submit(request.body, idempotency, proto::ListFieldsOf(*parsed.task));
    if (out.existed) {
      earlier = std::move(out.job);  // a concurrent submit with the key came first
    } else if (config_.hooks.submitted) {
      config_.hooks.submitted(out.job.id);
    }
    if (!earlier) return Accepted(out.job);
  }
  // Same key, other body: a client bug that must not get someone else's job back silently.
  if (earlier->task != request.body) {
    return ErrorResponse(
        ErrorCode::kIdempotencyKeyReused,
        "the Idempotency-Key was used before with a different task (job " + earlier->id + ")");
  }
  return Accepted(*earlier);
}

HttpResponse Router::GetJob(const std::string& id, const HttpRequest& request) {
  JobDocumentCache* cache = config_.cache;
  // Read before the cache and the store are: a document read before a later invalidation is
  // refused by Put (it may be stale).
  const std::uint64_t epoch = cache ? cache->epoch() : 0;
  std::shared_ptr<const EncodedDocument> doc = cache ? cache->Find(id) : nullptr;
  bool cacheable = doc != nullptr;
  bool changed = false;
  if (!doc) {
    const auto job = store_.Get(id);
    if (!job) return ErrorResponse(ErrorCode::kNotFound, "no job " + id);
    std::string body = JobDocumentText(*job);
    if (job->state == JobState::kSucceeded) {
      json executions = json::array();
      for (const ExecutionRecord& e : store_.ExecutionsOf(id)) {
        executions.push_back(
            {{"id", e.id},
             {"driver", e.driver},
             {"status", ToString(e.state)},
             {"springs", ExecutionDocument(e)["springs"].value("set", "optimal")}});
      }
      body.pop_back();
      body += ",\"executions\":" + executions.dump() + "}";
    }
    doc = std::make_shared<const EncodedDocument>(EncodeDocument(std::move(body)));
    // Only a final job's document stays as it is (until its executions change: the hub says).
    cacheable = IsFinal(job->state);
    changed = true;
  }
  if (WantsGzip(*doc, request) && !doc->gzip) {
    doc = std::make_shared<const EncodedDocument>(WithGzip(*doc));
    changed = true;
  }
  if (cache && cacheable && changed) cache->Put(id, doc, epoch);
  return EncodedResponse(*doc, request);
}

HttpResponse Router::CancelJob(const std::string& id) {
  const auto job = store_.Get(id);
  if (!job) return ErrorResponse(ErrorCode::kNotFound, "no job " + id);
  if (IsFinal(job->state)) {
    return ErrorResponse(ErrorCode::kConflict,
                         "job " + id + " is already " + std::string(ToString(job->state)));
  }
  if (!store_.Cancel(id)) {  // it finished a moment ago
    const auto now = store_.Get(id);
    return ErrorResponse(ErrorCode::kConflict,
                         "job " + id + " is already " +
                             std::string(ToString(now ? now->state : JobState::kCancelled)));
  }
  // Only final documents are cached, and a cancelled job was not final: dropped all the same,
  // so that no reader of the old state can leave it behind.
  if (config_.cache) config_.cache->Invalidate(id);
  if (config_.hooks.cancelled) config_.hooks.cancelled(id);
  return Json(200, {{"id", id}, {"status", "cancelled"}});
}

HttpResponse Router::ListJobs(const std::map<std::string, std::string>& query) {
  int limit = 50;
  if (const auto it = query.find("limit"); it != query.end()) {
    try {
      std::size_t used = 0;
      limit = std::stoi(it->second, &used);
      if (used != it->second.size() || limit < 1 || limit > 1000) throw std::out_of_range("");
    } catch (const std::exception&) {
      return ErrorResponse(ErrorCode::kInvalidValue, "limit must be an integer in [1, 1000]",
                           "limit");
    }
  }
  const auto before = query.find("before");
  const std::vector<JobSummary> list =
      store_.List(limit, before == query.end() ? "" : before->second);
  // Written as text, members in the order nlohmann's sorted objects gave: a DOM of 50 items
  // built and printed again was most of a page's CPU (bench/README.md, bench_reads).
  std::string body = "{\"jobs\":[";
  body.reserve(512 * list.size() + 64);
  auto text_or_null = [&body](const std::string& text) {
    if (text.empty()) {
      body += "null";
    } else {
      AppendJsonString(body, text);
    }
  };
  for (const JobSummary& j : list) {
    if (&j != &list.front()) body += ',';
    body += "{\"actuator\":";
    text_or_null(j.actuator);
    body += ",\"created_ms\":" + std::to_string(j.created_ms);
    if (j.finished_ms) body += ",\"finished_ms\":" + std::to_string(j.finished_ms);
    body += ",\"id\":";
    AppendJsonString(body, j.id);
    body += ",\"index\":";
    text_or_null(j.index);
    body += ",\"name\":";
    text_or_null(j.name);
    body += ",\"savings_vs_rigid\":";
    body += j.savings_vs_rigid ? json(*j.savings_vs_rigid).dump() : "null";
    if (j.started_ms) body += ",\"started_ms\":" + std::to_string(j.started_ms);
    body += ",\"status\":\"";
    body += ToString(j.state);
    // The stiffness array as the store read it out of the result (JSON the daemon wrote).
    body += "\",\"stiffness\":";
    body += j.stiffness.empty() ? "null" : j.stiffness;
    body += ",\"trajectory\":";
    text_or_null(j.trajectory);
    body += '}';
  }
  body += ']';
  if (static_cast<int>(list.size()) == limit) {
    body += ",\"next\":";
    AppendJsonString(body, list.back().id);
  }
  body += '}';
  HttpResponse r;
  r.body = std::move(body);
  return r;
}

}  // namespace springtune::server
