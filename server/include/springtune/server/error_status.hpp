// The one place where an error code gets its HTTP status (style.md: "errors map to HTTP status
// in exactly one place"). Every error answer of the daemon names a code of this table and takes
// its status from it: a call site says what went wrong, never which status that is. The codes
// are those of server/API.md and, for a request's document, of proto/README.md; contract.md
// names some of them and their statuses (400 an invalid task, 404 an unknown driver, 409
// `model`), so none is ever renamed. A job's own failure codes (`solver_failed`,
// `worker_crashed`, ...) are not here: they are data in a 200 job document, not answers.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace springtune::server {

enum class ErrorCode {
  // The request's document is not what its reader expects (proto's codes).
  kParseError,
  kTypeError,
  kUnknownField,
  kMissingField,
  kInvalidValue,
  kMismatch,
  kTooLarge,
  kOutOfRange,
  kUnsupported,
  kProtocolVersion,
  // The request itself.
  kBadRequest,
  kHeadersTooLarge,
  kPayloadTooLarge,
  kUnauthorized,
  kForbidden,
  kNotFound,
  kMethodNotAllowed,
  kUpgradeRequired,
  // What the request asks cannot be done now or to this resource.
  kConflict,
  kNotDispatchable,
  kModel,
  kBusy,
  kIdempotencyKeyReused,
  kQueueFull,
  // The daemon.
  kUnavailable,
  kStoreFailing,
  kInternal,  // keep last: kErrorCodeCount counts up to it
};

inline constexpr std::size_t kErrorCodeCount = static_cast<std::size_t>(ErrorCode::kInternal) + 1;

struct ErrorStatus {
  ErrorCode code;
  std::string_view name;  // on the wire: the error document's "code"
  int status;             // the HTTP status of every answer with this code
};

// The table, one entry per code in the order of the enum.
const std::array<ErrorStatus, kErrorCodeCount>& ErrorStatusTable();

std::string_view NameOf(ErrorCode code);
int HttpStatusOf(ErrorCode code);
// The code of a wire name ("not_found"), nothing for a name the table does not have.
std::optional<ErrorCode> ErrorCodeNamed(std::string_view name);

}  // namespace springtune::server
