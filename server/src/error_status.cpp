// The error code -> HTTP status table (error_status.hpp).
#include "springtune/server/error_status.hpp"

namespace springtune::server {
namespace {

constexpr std::array<ErrorStatus, kErrorCodeCount> kTable = {{
    {ErrorCode::kParseError, "parse_error", 400},
    {ErrorCode::kTypeError, "type_error", 400},
    {ErrorCode::kUnknownField, "unknown_field", 400},
    {ErrorCode::kMissingField, "missing_field", 400},
    {ErrorCode::kInvalidValue, "invalid_value", 400},
    {ErrorCode::kMismatch, "mismatch", 400},
    {ErrorCode::kTooLarge, "too_large", 400},
    {ErrorCode::kOutOfRange, "out_of_range", 400},
    {ErrorCode::kUnsupported, "unsupported", 400},
    {ErrorCode::kProtocolVersion, "protocol_version", 400},
    {ErrorCode::kBadRequest, "bad_request", 400},
    {ErrorCode::kHeadersTooLarge, "headers_too_large", 431},
    {ErrorCode::kPayloadTooLarge, "payload_too_large", 413},
    {ErrorCode::kUnauthorized, "unauthorized", 401},
    {ErrorCode::kForbidden, "forbidden", 403},
    {ErrorCode::kNotFound, "not_found", 404},
    {ErrorCode::kMethodNotAllowed, "method_not_allowed", 405},
    {ErrorCode::kUpgradeRequired, "upgrade_required", 426},
    {ErrorCode::kConflict, "conflict", 409},
    {ErrorCode::kNotDispatchable, "not_dispatchable", 409},
    {ErrorCode::kModel, "model", 409},
    {ErrorCode::kBusy, "busy", 409},
    {ErrorCode::kIdempotencyKeyReused, "idempotency_key_reused", 422},
    {ErrorCode::kQueueFull, "queue_full", 429},
    {ErrorCode::kUnavailable, "unavailable", 503},
    {ErrorCode::kStoreFailing, "store_failing", 503},
    {ErrorCode::kInternal, "internal", 500},
}};

// Lookups index the table by the enum: each entry must sit at its code's place.
constexpr bool InEnumOrder() {
  for (std::size_t i = 0; i < kErrorCodeCount; ++i) {
    if (static_cast<std::size_t>(kTable[i].code) != i) return false;
  }
  return true;
}
static_assert(InEnumOrder(), "kTable lists every ErrorCode once, in the order of the enum");

// A wire name read back must give one code.
constexpr bool NamesDistinct() {
  for (std::size_t i = 0; i < kErrorCodeCount; ++i) {
    for (std::size_t j = i + 1; j < kErrorCodeCount; ++j) {
      if (kTable[i].name == kTable[j].name) return false;
    }
  }
  return true;
}
static_assert(NamesDistinct(), "two codes of kTable share a name");

}  // namespace

const std::array<ErrorStatus, kErrorCodeCount>& ErrorStatusTable() { return kTable; }

std::string_view NameOf(ErrorCode code) { return kTable.at(static_cast<std::size_t>(code)).name; }

int HttpStatusOf(ErrorCode code) { return kTable.at(static_cast<std::size_t>(code)).status; }

std::optional<ErrorCode> ErrorCodeNamed(std::string_view name) {
  for (const ErrorStatus& entry : kTable) {
    if (entry.name == name) return entry.code;
  }
  return std::nullopt;
}

}  // namespace springtune::server
