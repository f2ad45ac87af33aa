// Private to the server: client-supplied text (a request target, a driver's name or software,
// a parser's message quoting a peer's bytes) as it may go into a log line. Control characters,
// quotes, backslashes and bytes above 0x7e are written as escapes, so that a peer cannot forge
// a line (a `\n` followed by `info job X succeeded`) or a terminal escape sequence.
#pragma once

#include <algorithm>
#include <cstdio>
#include <string>
#include <string_view>

namespace springtune::server {

inline std::string LogText(std::string_view text, std::size_t max_length = 512) {
  std::string out;
  out.reserve(std::min(text.size(), max_length) + 8);
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (out.size() >= max_length) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\\') {
      out += "\\\\";
    } else if (c == '"') {
      out += "\\\"";
    } else if (c < 0x20 || c > 0x7e) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", c);
      out += escaped;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace springtune::server
