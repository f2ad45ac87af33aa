// The daemon's pure router (style.md: Beast's examples, userver's thin handlers): an HTTP
// request in, a response out, no sockets, so that every call of contract.md is unit-tested
// here and the session only adapts Beast to it. Errors map to HTTP status in exactly one place
// (ErrorResponse), always as the contract's error document. Authorisation: bearer tokens with
// roles from a token file (`TOKEN ROLE[,ROLE...]` a line, `#` comments), compared in constant
// time; with no token table the daemon runs open (the listener only binds loopback then).
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "springtune/server/job_store.hpp"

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
  std::string content_type = "application/json";
  std::vector<std::pair<std::string, std::string>> headers;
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

struct RouterConfig {
  std::size_t max_queued = 10000;    // 429 beyond
  int retry_after_s = 5;             // the Retry-After of a 429
  std::optional<TokenTable> tokens;  // none: open (loopback only)
};

class Router {
 public:
  Router(JobStore& store, RouterConfig config);
  HttpResponse Route(const HttpRequest& request);

 private:
  HttpResponse SubmitJob(const HttpRequest& request);
  HttpResponse GetJob(const std::string& id);
  HttpResponse CancelJob(const std::string& id);
  HttpResponse ListJobs(const std::map<std::string, std::string>& query);

  JobStore& store_;
  RouterConfig config_;
};

// The contract's error document with its status.
HttpResponse ErrorResponse(int status, const std::string& code, const std::string& message,
                           const std::string& path = "");

}  // namespace springtune::server
