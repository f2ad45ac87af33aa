// The error document every springtune program and endpoint answers with when something is
// wrong (contract.md): {"error": {"code", "message", "path"}}. `code` is one of a small, stable
// set that scripts branch on (listed in proto/README.md); `message` is for people and names the
// field, what was expected and what came; `path` is the RFC 6901 JSON pointer of the field to
// blame, empty when no single field is (then it is left out of the document).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace springtune::proto {

struct Error {
  std::string code;
  std::string message;
  std::string path;
};

// {"error": {"code", "message", "path"}}, "path" omitted when empty. Text that is not valid
// UTF-8 is repaired (U+FFFD), so the document can always be serialised.
nlohmann::json ErrorDocument(const Error& error);

// One reference token of a JSON pointer: "~" -> "~0", "/" -> "~1" (RFC 6901 §3).
std::string EscapePointerToken(std::string_view token);

}  // namespace springtune::proto
