// Private to proto: JSON text -> nlohmann::json, with the errors the wire format promises.
// nlohmann's own parse() throws, reports a number too large for a double ("1e999") without
// saying where it was, and builds any depth; this SAX builder keeps the JSON pointer of the
// value being read, so that such a number is "invalid_value" at its path, turns syntax errors
// into "parse_error" with the byte offset, and refuses nesting deeper than kMaxNestingDepth
// ("too_large") so that no later walk over the document can exhaust the stack.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "springtune/proto/error.hpp"

namespace springtune::proto::detail {

// On success fills *out and returns nullopt. Never throws.
std::optional<Error> ParseJsonText(std::string_view text, nlohmann::json* out);

}  // namespace springtune::proto::detail
