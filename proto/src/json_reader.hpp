// Private to proto: the checks every document parser is made of. Each reads one JSON value at a
// known JSON pointer and either returns it in the wanted C++ type or throws Failure with the
// error code and a message of the form "<path>: expected <what>, got <what came>". Failure is
// caught at the parser's entry point only (ParseTaskJson), which never lets anything escape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "springtune/proto/error.hpp"

namespace springtune::proto::detail {

struct Failure {
  Error error;
};

[[noreturn]] void Fail(std::string code, const std::string& path, const std::string& message);

// Fails with "invalid_value": "<path>: expected <expected>, got <got>".
void Expect(bool ok, const std::string& path, const std::string& expected, const std::string& got);

std::string Child(const std::string& path, std::string_view key);
std::string Child(const std::string& path, std::size_t index);

// Short description of a value for a message: `-0.2`, `"abc"`, `null`, `an array of 3 values`.
std::string Describe(const nlohmann::json& value);
std::string FormatNumber(double value);

// Replaces ill-formed UTF-8 with U+FFFD so that the text can be serialised as JSON.
std::string SanitizeUtf8(std::string_view text);
std::size_t CodePoints(std::string_view text);

// True when the value nests objects/arrays deeper than max_depth (iterative: any depth is safe).
bool DeeperThan(const nlohmann::json& value, int max_depth);

// Typed reads of one value. Numbers must be finite ("invalid_value"), integers must be integral
// ("type_error" for 2.5), anything of the wrong JSON type is "type_error". `unit` is shown in
// the message ("m", "kg"), empty for none.
double ReadNumber(const nlohmann::json& value, const std::string& path, std::string_view unit);
std::int64_t ReadInteger(const nlohmann::json& value, const std::string& path);
std::string ReadString(const nlohmann::json& value, const std::string& path);
bool ReadBoolean(const nlohmann::json& value, const std::string& path);
const nlohmann::json& ReadArray(const nlohmann::json& value, const std::string& path);
// The string must be one of `choices` ("invalid_value" otherwise); returns its position.
int ReadChoice(const nlohmann::json& value, const std::string& path,
               std::initializer_list<const char*> choices);

// A JSON object being read. The constructor fails with "type_error" if the value is not an
// object and with "unknown_field" (suggesting the closest allowed name) if a member is not one
// of `allowed`.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& value, std::string path,
               std::initializer_list<const char*> allowed);

  const std::string& path() const { return path_; }
  std::string PathOf(std::string_view key) const { return Child(path_, key); }

  // nullptr when the member is absent.
  const nlohmann::json* Find(std::string_view key) const;
  // Fails with "missing_field" (at the member's own pointer) when absent.
  const nlohmann::json& Require(std::string_view key) const;

  double RequireNumber(std::string_view key, std::string_view unit) const;
  // Absent or null -> nullopt.
  std::optional<double> OptionalNumber(std::string_view key, std::string_view unit) const;
  std::optional<std::int64_t> OptionalInteger(std::string_view key) const;

 private:
  const nlohmann::json& value_;
  std::string path_;
};

}  // namespace springtune::proto::detail
