// The value checks of json_reader.hpp and the text helpers behind the error messages.
#include "json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <utility>

namespace springtune::proto::detail {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxShownString = 40;  // code points of a string value shown in a message

// Levenshtein distance, for "did you mean" on unknown fields (keys are short).
std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// Length of the well-formed UTF-8 sequence starting at s[i], 0 if ill-formed (RFC 3629: no
// overlong forms, no surrogates, nothing above U+10FFFF).
std::size_t Utf8SequenceLength(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

std::string Quote(std::string_view text) {
  std::string shown;
  std::size_t points = 0;
  for (std::size_t i = 0; i < text.size() && points < kMaxShownString; ++points) {
    const std::size_t n = std::max<std::size_t>(Utf8SequenceLength(text, i), 1);
    shown.append(text.substr(i, n));
    i += n;
  }
  const bool cut = shown.size() < text.size();
  // json::dump escapes quotes and control characters; replace keeps it from throwing.
  return json(SanitizeUtf8(shown)).dump(-1, ' ', false, json::error_handler_t::replace) +
         (cut ? "..." : "");
}

}  // namespace

void Fail(std::string code, const std::string& path, const std::string& message) {
  throw Failure{Error{std::move(code), message, path}};
}

void Expect(bool ok, const std::string& path, const std::string& expected, const std::string& got) {
  if (!ok) Fail("invalid_value", path, path + ": expected " + expected + ", got " + got);
}

std::string Child(const std::string& path, std::string_view key) {
  return path + "/" + EscapePointerToken(key);
}

std::string Child(const std::string& path, std::size_t index) {
  return path + "/" + std::to_string(index);
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "NaN";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return json(value).dump();  // shortest text that reads back to the same double
}

std::string Describe(const json& value) {
  switch (value.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return value.get<bool>() ? "true" : "false";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return value.dump();
    case json::value_t::number_float:
      return FormatNumber(value.get<double>());
    case json::value_t::string:
      return "the string " + Quote(value.get_ref<const std::string&>());
    case json::value_t::array:
      return value.empty() ? "an empty array"
                           : "an array of " + std::to_string(value.size()) +
                                 (value.size() == 1 ? " value" : " values");
    case json::value_t::object:
      return value.empty() ? "an empty object" : "an object";
    case json::value_t::binary:
      return "binary data";
    case json::value_t::discarded:
      return "nothing";
  }
  return "an unknown value";
}

std::string SanitizeUtf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = Utf8SequenceLength(text, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

std::size_t CodePoints(std::string_view text) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < text.size(); ++count) {
    i += std::max<std::size_t>(Utf8SequenceLength(text, i), 1);
  }
  return count;
}

bool DeeperThan(const json& value, int max_depth) {
  std::vector<std::pair<const json*, int>> stack{{&value, 1}};
  while (!stack.empty()) {
    const auto [v, depth] = stack.back();
    stack.pop_back();
    if (!v->is_structured()) continue;
    if (depth > max_depth) return true;
    for (const json& child : *v) stack.emplace_back(&child, depth + 1);
  }
  return false;
}

double ReadNumber(const json& value, const std::string& path, std::string_view unit) {
  const std::string what = unit.empty() ? "a number" : "a number (" + std::string(unit) + ")";
  if (!value.is_number()) {
    Fail("type_error", path, path + ": expected " + what + ", got " + Describe(value));
  }
  const double x = value.get<double>();
  Expect(std::isfinite(x), path, "a finite number", FormatNumber(x));
  return x;
}

std::int64_t ReadInteger(const json& value, const std::string& path) {
  // 2^53: beyond it doubles skip integers, and every limit of the documents is far below.
  constexpr std::int64_t kLimit = std::int64_t{1} << 53;
  if (value.is_number_integer() && !value.is_number_unsigned()) {
    const std::int64_t x = value.get<std::int64_t>();
    Expect(x >= -kLimit && x <= kLimit, path, "an integer of reasonable size", value.dump());
    return x;
  }
  if (value.is_number_unsigned()) {
    const std::uint64_t x = value.get<std::uint64_t>();
    Expect(x <= static_cast<std::uint64_t>(kLimit), path, "an integer of reasonable size",
           value.dump());
    return static_cast<std::int64_t>(x);
  }
  if (value.is_number_float()) {
    const double x = value.get<double>();
    Expect(std::isfinite(x), path, "a finite integer", FormatNumber(x));
    if (x != std::floor(x)) {
      Fail("type_error", path, path + ": expected an integer, got " + FormatNumber(x));
    }
    Expect(std::fabs(x) <= static_cast<double>(kLimit), path, "an integer of reasonable size",
           FormatNumber(x));
    return static_cast<std::int64_t>(x);  // 256.0 is the integer 256
  }
  Fail("type_error", path, path + ": expected an integer, got " + Describe(value));
}

std::string ReadString(const json& value, const std::string& path) {
  if (!value.is_string()) {
    Fail("type_error", path, path + ": expected a string, got " + Describe(value));
  }
  return value.get<std::string>();
}

bool ReadBoolean(const json& value, const std::string& path) {
  if (!value.is_boolean()) {
    Fail("type_error", path, path + ": expected true or false, got " + Describe(value));
  }
  return value.get<bool>();
}

const json& ReadArray(const json& value, const std::string& path) {
  if (!value.is_array()) {
    Fail("type_error", path, path + ": expected an array, got " + Describe(value));
  }
  return value;
}

int ReadChoice(const json& value, const std::string& path,
               std::initializer_list<const char*> choices) {
  std::string listed;
  for (const char* c : choices) listed += (listed.empty() ? "\"" : ", \"") + std::string(c) + "\"";
  if (!value.is_string()) {
    Fail("type_error", path, path + ": expected one of " + listed + ", got " + Describe(value));
  }
  const std::string& s = value.get_ref<const std::string&>();
  int i = 0;
  for (const char* c : choices) {
    if (s == c) return i;
    ++i;
  }
  Fail("invalid_value", path, path + ": expected one of " + listed + ", got " + Quote(s));
}

ObjectReader::ObjectReader(const json& value, std::string path,
                           std::initializer_list<const char*> allowed)
    : value_(value), path_(std::move(path)) {
  if (!value_.is_object()) {
    Fail(
        "type_error", path_,
        (path_.empty() ? "the document" : path_) + ": expected an object, got " + Describe(value_));
  }
  for (const auto& member : value_.items()) {
    const std::string& key = member.key();
    if (std::find_if(allowed.begin(), allowed.end(), [&](const char* a) { return key == a; }) !=
        allowed.end()) {
      continue;
    }
    std::string listed, closest;
    std::size_t best = 3;  // suggest only names within two edits
    for (const char* a : allowed) {
      listed += (listed.empty() ? "" : ", ") + std::string(a);
      const std::size_t d = EditDistance(key, a);
      if (d < best) {
        best = d;
        closest = a;
      }
    }
    const std::string where = PathOf(key);
    std::string message = where + ": unknown field " + Quote(key);
    if (!closest.empty()) message += " (did you mean \"" + closest + "\"?)";
    message += "; the fields here are: " + listed;
    Fail("unknown_field", where, message);
  }
}

const json* ObjectReader::Find(std::string_view key) const {
  const auto it = value_.find(std::string(key));
  return it == value_.end() ? nullptr : &*it;
}

const json& ObjectReader::Require(std::string_view key) const {
  const json* v = Find(key);
  if (v == nullptr) {
    const std::string where = PathOf(key);
    Fail("missing_field", where,
         where + ": required field \"" + std::string(key) + "\" is missing");
  }
  return *v;
}

double ObjectReader::RequireNumber(std::string_view key, std::string_view unit) const {
  return ReadNumber(Require(key), PathOf(key), unit);
}

std::optional<double> ObjectReader::OptionalNumber(std::string_view key,
                                                   std::string_view unit) const {
  const json* v = Find(key);
  if (v == nullptr || v->is_null()) return std::nullopt;
  return ReadNumber(*v, PathOf(key), unit);
}

std::optional<std::int64_t> ObjectReader::OptionalInteger(std::string_view key) const {
  const json* v = Find(key);
  if (v == nullptr) return std::nullopt;
  return ReadInteger(*v, PathOf(key));
}

}  // namespace springtune::proto::detail
