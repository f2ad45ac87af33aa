// Errors as values for the springtune client library (style.md: outcomes are data, not
// exceptions). Every call answers an Outcome<T>: the value, or a ClientError that says who is to
// blame. A ClientError carries the server's error document {"error": {"code", "message",
// "path"}} (contract.md) when the server answered one, and otherwise one of the client's own
// codes below, with a message that names the server address, so that a CLI can print it as the
// same error document and a script can branch on `code` alone.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace springtune::client {

struct ClientError {
  int http_status = 0;  // the server's status; 0 when no answer came (transport, bad URL, ...)
  std::string code;
  std::string message;
  std::string path;  // JSON pointer of the field to blame; empty when no single field is
  // The answer's X-Request-Id, when the server sent one: its line in the daemon's log. `= {}`
  // keeps `{status, code, message, path}` a complete initialiser (-Wmissing-field-initializers).
  std::string request_id = {};
};

// The client's own codes, next to the server's (proto/README.md, server/API.md).
inline constexpr const char* kBadUrl = "bad_url";                    // the base URL; no request
inline constexpr const char* kInvalidArgument = "invalid_argument";  // a call's argument
inline constexpr const char* kUnreachable = "unreachable";  // name not resolved, connect failed
inline constexpr const char* kTimeout = "timeout";          // no answer in time
inline constexpr const char* kTransportError = "transport_error";  // the connection broke
inline constexpr const char* kBadResponse = "bad_response";  // not the document API.md promises
inline constexpr const char* kHttpError = "http_error";      // a 4xx/5xx without error document

// The value or the error. Implicit from both, like std::optional, so that a call can
// `return value;` or `return ClientError{...};`. value() on an error is a bug and throws
// std::bad_variant_access.
template <typename T>
class Outcome {
 public:
  Outcome(T value)  // NOLINT(google-explicit-constructor): the point of the type
      : state_(std::in_place_index<0>, std::move(value)) {}
  Outcome(ClientError error)  // NOLINT(google-explicit-constructor): the point of the type
      : state_(std::in_place_index<1>, std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { return std::get<0>(state_); }
  const T& value() const& { return std::get<0>(state_); }
  T&& value() && { return std::get<0>(std::move(state_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const ClientError& error() const { return std::get<1>(state_); }

 private:
  std::variant<T, ClientError> state_;
};

// A 4xx/5xx answer as a ClientError. The body is decoded as the contract's error document
// when it is one (code, message and path taken as they are; a missing message gets one that
// names the status); anything else (a proxy's HTML page, an empty body) becomes kHttpError
// with the status, the reason and the start of the body. `server` ("http://HOST:PORT") and
// `what` ("GET /v1/jobs/x") are named in the messages the client writes itself.
ClientError ErrorFromResponse(int http_status, std::string_view reason, std::string_view body,
                              std::string_view server, std::string_view what);

}  // namespace springtune::client
