// The error document (error.hpp).
#include "springtune/proto/error.hpp"

#include "json_reader.hpp"

namespace springtune::proto {

nlohmann::json ErrorDocument(const Error& error) {
  nlohmann::json body = {{"code", detail::SanitizeUtf8(error.code)},
                         {"message", detail::SanitizeUtf8(error.message)}};
  if (!error.path.empty()) body["path"] = detail::SanitizeUtf8(error.path);
  return {{"error", std::move(body)}};
}

std::string EscapePointerToken(std::string_view token) {
  std::string out;
  out.reserve(token.size());
  for (const char c : token) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace springtune::proto
