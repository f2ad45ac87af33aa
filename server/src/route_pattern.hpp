// Private to the server: the path patterns of the router's route table (router.cpp). A pattern
// is the path itself, where `{id}` stands for one segment (the text up to the next `/`; empty
// only when more of the path follows, as `/v1/jobs//task` always reached the task of "") and a
// final `*` for any rest, empty included (`/assets/*`).
#pragma once

#include <string>
#include <string_view>

namespace springtune::server {

// Whether `path` matches `pattern`; *id is then the text `{id}` stood for (if any).
inline bool MatchesPattern(std::string_view pattern, std::string_view path, std::string* id) {
  constexpr std::string_view kId = "{id}";
  std::size_t p = 0, t = 0;
  while (p < pattern.size()) {
    if (pattern.substr(p, kId.size()) == kId) {
      std::size_t end = path.find('/', t);
      if (end == std::string_view::npos) end = path.size();
      p += kId.size();
      if (p == pattern.size() && end == t) return false;  // a final segment is never empty
      *id = std::string(path.substr(t, end - t));
      t = end;
      continue;
    }
    if (pattern[p] == '*') return true;
    if (t >= path.size() || path[t] != pattern[p]) return false;
    ++p;
    ++t;
  }
  return t == path.size();
}

}  // namespace springtune::server
