// The typed calls of client.hpp over the keep-alive connection (http_connection.hpp): build the
// request, check the status, decode the document API.md promises.
#include "springtune/client/client.hpp"

#include <boost/beast/http/field.hpp>
#include <boost/beast/http/verb.hpp>
#include <cctype>
#include <utility>

#include "http_connection.hpp"
#include "springtune/client/sse.hpp"

namespace springtune::client {
namespace {

namespace http = boost::beast::http;
using nlohmann::json;

// What a header value may hold: visible ASCII and spaces, never a line break that would end
// the header early (and let a value smuggle in headers of its own).
bool IsHeaderValue(std::string_view value, bool allow_space) {
  for (const char c : value) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u > 0x7e || (!allow_space && u == ' ')) return false;
  }
  return true;
}

// RFC 3986 §2.3: unreserved characters stay, everything else is %XX, so that an id cannot
// reach another path ("../") or start a query.
std::string PercentEncode(std::string_view text) {
  static constexpr char kHex[] = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) || c == '-' || c == '.' || c == '_' || c == '~') {
      out += c;
    } else {
      out += '%';
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  return out;
}

std::string StringMember(const json& object, const char* name) {
  const auto it = object.find(name);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

ClientError Invalid(const std::string& message) { return {0, kInvalidArgument, message, ""}; }

}  // namespace

bool IsFinalStatus(std::string_view status) {
  return status == "succeeded" || status == "failed" || status == "cancelled";
}

bool JobResult::finished() const { return IsFinalStatus(status); }

bool WatchSummary::finished() const { return IsFinalStatus(status); }

std::optional<ClientError> ClientOptions::Validate() const {
  const Outcome<BaseUrl> url = ParseBaseUrl(server);
  if (!url) return url.error();
  if (!IsHeaderValue(token, false)) {
    return Invalid("the token holds a space or a character that cannot go in an HTTP header");
  }
  if (request_timeout.count() <= 0) return Invalid("request_timeout must be positive");
  if (watch_idle_timeout.count() <= 0) return Invalid("watch_idle_timeout must be positive");
  if (max_response_bytes == 0) return Invalid("max_response_bytes must be positive");
  if (!IsHeaderValue(user_agent, true)) {
    return Invalid("the user agent holds a character that cannot go in an HTTP header");
  }
  return std::nullopt;
}

class Client::Impl {
 public:
  Impl(ClientOptions options, BaseUrl url)
      : options_(std::move(options)),
        url_(std::move(url)),
        where_(url_.ToString()),
        connection_(url_, options_.max_response_bytes) {}

  const BaseUrl& url() const { return url_; }
  const ClientOptions& options() const { return options_; }
  detail::HttpConnection& connection() { return connection_; }

  detail::Request MakeRequest(http::verb verb, const std::string& target,
                              const char* accept = "application/json") const {
    detail::Request request{verb, target, 11};
    request.set(http::field::host, url_.Authority());
    request.set(http::field::user_agent, options_.user_agent);
    request.set(http::field::accept, accept);
    if (!options_.token.empty())
      request.set(http::field::authorization, "Bearer " + options_.token);
    return request;
  }

  // A 2xx answer, or the error the answer says.
  Outcome<detail::Answer> Send(const detail::Request& request, bool may_resend) {
    Outcome<detail::Answer> answer =
        connection_.Exchange(request, options_.request_timeout, may_resend);
    if (!answer) return answer;
    if (answer->status < 200 || answer->status > 299) return HttpError(*answer, request);
    return answer;
  }

  ClientError HttpError(const detail::Answer& answer, const detail::Request& request) const {
    ClientError error =
        ErrorFromResponse(answer.status, answer.reason, answer.body, where_, What(request));
    if (!answer.retry_after.empty()) error.message += " (retry after " + answer.retry_after + " s)";
    error.request_id = answer.request_id;
    return error;
  }

  // The JSON body of a 2xx answer.
  Outcome<json> Call(const detail::Request& request, bool may_resend) {
    Outcome<detail::Answer> answer = Send(request, may_resend);
    if (!answer) return answer.error();
    return ParseBody(answer->body, request);
  }

  Outcome<json> ParseBody(const std::string& body, const detail::Request& request) const {
    try {
      return json::parse(body);
    } catch (const json::parse_error& e) {
      return BadResponse(request, std::string("the body is not JSON: ") + e.what());
    }
  }

  ClientError BadResponse(const detail::Request& request, const std::string& why) const {
    return {0, kBadResponse, where_ + " answered " + What(request) + " unexpectedly: " + why, ""};
  }

  Outcome<JobRef> ToJobRef(Outcome<json> doc, const detail::Request& request) const {
    if (!doc) return doc.error();
    JobRef ref;
    if (doc->is_object()) {
      ref.id = StringMember(*doc, "id");
      ref.status = StringMember(*doc, "status");
    }
    if (ref.id.empty() || ref.status.empty()) {
      return BadResponse(request, "no \"id\" and \"status\" in " + doc->dump());
    }
    ref.document = std::move(doc.value());
    return ref;
  }

  static std::string What(const detail::Request& request) {
    return std::string(request.method_string()) + " " + std::string(request.target());
  }

 private:
  ClientOptions options_;
  BaseUrl url_;
  std::string where_;
  detail::HttpConnection connection_;
};

Outcome<Client> Client::Create(ClientOptions options) {
  if (auto error = options.Validate()) return *error;
  BaseUrl url = ParseBaseUrl(options.server).value();
  return Client(std::make_unique<Impl>(std::move(options), std::move(url)));
}

Client::Client(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Client::Client(Client&&) noexcept = default;
Client& Client::operator=(Client&&) noexcept = default;
Client::~Client() = default;

const BaseUrl& Client::server() const { return impl_->url(); }

Outcome<JobRef> Client::Submit(std::string_view task_json, std::string_view idempotency_key) {
  if (!IsHeaderValue(idempotency_key, true)) {
    return Invalid("the idempotency key holds a character that cannot go in an HTTP header");
  }
  detail::Request request = impl_->MakeRequest(http::verb::post, "/v1/jobs");
  request.set(http::field::content_type, "application/json");
  if (!idempotency_key.empty()) request.set("Idempotency-Key", std::string(idempotency_key));
  request.body() = std::string(task_json);
  request.prepare_payload();
  // Without a key a resent POST could queue the task twice; with one the server dedups it.
  return impl_->ToJobRef(impl_->Call(request, !idempotency_key.empty()), request);
}

Outcome<json> Client::GetJob(std::string_view id) {
  if (id.empty()) return Invalid("the job id is empty");
  const detail::Request request =
      impl_->MakeRequest(http::verb::get, "/v1/jobs/" + PercentEncode(id));
  Outcome<json> doc = impl_->Call(request, true);
  if (doc && (!doc->is_object() || StringMember(*doc, "status").empty())) {
    return impl_->BadResponse(request, "a job document without \"status\"");
  }
  return doc;
}

Outcome<JobResult> Client::Result(std::string_view id) {
  Outcome<json> doc = GetJob(id);
  if (!doc) return doc.error();
  JobResult job;
  job.status = StringMember(*doc, "status");
  if (job.status == "succeeded") {
    job.result = doc->value("result", json());
    if (!job.result.is_object()) {
      return ClientError{0, kBadResponse,
                         impl_->url().ToString() + ": job " + std::string(id) +
                             " succeeded but its document has no result",
                         ""};
    }
  } else if (job.status == "failed") {
    job.error = doc->value("error", json());
    if (!job.error.is_object() || StringMember(job.error, "code").empty()) {
      job.error = {{"code", kBadResponse},
                   {"message", "job " + std::string(id) + " failed without an error code"}};
    }
  }
  job.document = std::move(doc.value());
  return job;
}

Outcome<JobRef> Client::Cancel(std::string_view id) {
  if (id.empty()) return Invalid("the job id is empty");
  const detail::Request request =
      impl_->MakeRequest(http::verb::delete_, "/v1/jobs/" + PercentEncode(id));
  return impl_->ToJobRef(impl_->Call(request, true), request);
}

Outcome<JobPage> Client::List(int limit, std::string_view before) {
  if (limit < 0) return Invalid("the limit must be positive (0: the server's default)");
  std::string target = "/v1/jobs";
  std::string separator = "?";
  if (limit > 0) {
    target += separator + "limit=" + std::to_string(limit);
    separator = "&";
  }
  if (!before.empty()) target += separator + "before=" + PercentEncode(before);
  const detail::Request request = impl_->MakeRequest(http::verb::get, target);
  Outcome<json> doc = impl_->Call(request, true);
  if (!doc) return doc.error();
  const auto jobs = doc->is_object() ? doc->find("jobs") : doc->end();
  if (!doc->is_object() || jobs == doc->end() || !jobs->is_array()) {
    return impl_->BadResponse(request, "no \"jobs\" array");
  }
  JobPage page;
  for (const json& entry : *jobs) {
    if (!entry.is_object()) return impl_->BadResponse(request, "a job entry is not an object");
    JobSummary job{StringMember(entry, "id"), StringMember(entry, "status"), 0};
    const auto created = entry.find("created_ms");
    if (created != entry.end() && created->is_number())
      job.created_ms = created->get<std::int64_t>();
    page.jobs.push_back(std::move(job));
  }
  page.next = StringMember(*doc, "next");
  page.document = std::move(doc.value());
  return page;
}

Outcome<HealthReport> Client::Health() {
  const detail::Request request = impl_->MakeRequest(http::verb::get, "/healthz");
  Outcome<detail::Answer> answer =
      impl_->connection().Exchange(request, impl_->options().request_timeout, true);
  if (!answer) return answer.error();
  // 503 {"status": "draining"} is an answer about health, not a failed call (API.md).
  if (answer->status == 200 || answer->status == 503) {
    const json doc = json::parse(answer->body, nullptr, false);
    if (doc.is_object() && !StringMember(doc, "status").empty()) {
      return HealthReport{answer->status, StringMember(doc, "status"), doc};
    }
  }
  if (answer->status >= 400) return impl_->HttpError(*answer, request);
  return impl_->BadResponse(request, "no \"status\" in the health document");
}

Outcome<std::string> Client::Metrics() {
  const detail::Request request = impl_->MakeRequest(http::verb::get, "/metrics", "text/plain");
  Outcome<detail::Answer> answer = impl_->Send(request, true);
  if (!answer) return answer.error();
  return std::move(answer->body);
}

Outcome<json> Client::OpenApi() {
  return impl_->Call(impl_->MakeRequest(http::verb::get, "/v1/openapi.json"), true);
}

Outcome<std::string> Client::GetTask(std::string_view id) {
  if (id.empty()) return Invalid("the job id is empty");
  const detail::Request request =
      impl_->MakeRequest(http::verb::get, "/v1/jobs/" + PercentEncode(id) + "/task");
  Outcome<detail::Answer> answer = impl_->Send(request, true);
  if (!answer) return answer.error();
  return std::move(answer->body);
}

Outcome<json> Client::Executions(std::string_view job) {
  if (job.empty()) return Invalid("the job id is empty");
  return impl_->Call(
      impl_->MakeRequest(http::verb::get, "/v1/jobs/" + PercentEncode(job) + "/executions"), true);
}

Outcome<json> Client::Dispatch(std::string_view job, std::string_view driver, int cycles) {
  return Dispatch(job, driver, cycles, json());
}

Outcome<json> Client::Dispatch(std::string_view job, std::string_view driver, int cycles,
                               const json& springs) {
  if (job.empty()) return Invalid("the job id is empty");
  if (driver.empty()) return Invalid("the driver name is empty");
  if (cycles < 1) return Invalid("cycles must be at least 1");
  detail::Request request =
      impl_->MakeRequest(http::verb::post, "/v1/jobs/" + PercentEncode(job) + "/dispatch");
  request.set(http::field::content_type, "application/json");
  json body = {{"driver", std::string(driver)}, {"cycles", cycles}};
  if (!springs.is_null()) body["springs"] = springs;
  request.body() = body.dump();
  request.prepare_payload();
  // Not resent: a second dispatch would run the arm twice.
  Outcome<json> doc = impl_->Call(request, false);
  if (doc && (!doc->is_object() || StringMember(*doc, "execution").empty())) {
    return impl_->BadResponse(request, "no \"execution\" in the answer");
  }
  return doc;
}

Outcome<json> Client::GetExecution(std::string_view id) {
  if (id.empty()) return Invalid("the execution id is empty");
  const detail::Request request =
      impl_->MakeRequest(http::verb::get, "/v1/executions/" + PercentEncode(id));
  Outcome<json> doc = impl_->Call(request, true);
  if (doc && (!doc->is_object() || StringMember(*doc, "status").empty())) {
    return impl_->BadResponse(request, "an execution document without \"status\"");
  }
  return doc;
}

Outcome<json> Client::Telemetry(std::string_view execution) {
  if (execution.empty()) return Invalid("the execution id is empty");
  return impl_->Call(
      impl_->MakeRequest(http::verb::get,
                         "/v1/executions/" + PercentEncode(execution) + "/telemetry"),
      true);
}

Outcome<json> Client::Drivers() {
  const detail::Request request = impl_->MakeRequest(http::verb::get, "/v1/drivers");
  Outcome<json> doc = impl_->Call(request, true);
  if (doc && !doc->is_array()) return impl_->BadResponse(request, "not an array of drivers");
  return doc;
}

Outcome<WatchSummary> Client::Watch(std::string_view id, const WatchHandler& on_event) {
  if (id.empty()) return Invalid("the job id is empty");
  return Follow("/v1/jobs/" + PercentEncode(id) + "/events", on_event);
}

Outcome<WatchSummary> Client::WatchAll(const WatchHandler& on_event) {
  return Follow("/v1/events", on_event);
}

Outcome<WatchSummary> Client::Follow(const std::string& target, const WatchHandler& on_event) {
  const detail::Request request = impl_->MakeRequest(http::verb::get, target, "text/event-stream");
  WatchSummary summary;
  SseParser parser;
  SseParser::Status status = SseParser::Status::kOk;
  const auto on_sse = [&](const SseEvent& event) {
    json data = json::parse(event.data, nullptr, false);
    if (data.is_discarded()) data = event.data;
    if (event.type == "state" && data.is_object()) summary.status = StringMember(data, "status");
    ++summary.events;
    if (on_event && !on_event(event.type, data)) {
      summary.stopped = true;
      return false;
    }
    return true;
  };
  Outcome<detail::Answer> answer = impl_->connection().Stream(
      request, impl_->options().watch_idle_timeout, [&](std::string_view bytes) {
        status = parser.Feed(bytes, on_sse);
        return status == SseParser::Status::kOk;
      });
  if (!answer) return answer.error();
  if (status == SseParser::Status::kTooLong) {
    return impl_->BadResponse(request, "an event longer than the parser's limit");
  }
  if (!answer->streamed) {
    if (answer->status >= 400) return impl_->HttpError(*answer, request);
    return impl_->BadResponse(request, "HTTP " + std::to_string(answer->status) + " with type \"" +
                                           answer->content_type + "\", not an event stream");
  }
  return summary;
}

}  // namespace springtune::client
