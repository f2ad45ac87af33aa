// The one table of error codes and their HTTP statuses (error_status.hpp), walked exhaustively:
// every code once, at its place, with one name and one status, and that status the one
// server/API.md and contract.md give it; and ErrorResponse answers every code with its status.
#include "springtune/server/error_status.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cstddef>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "springtune/server/router.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;

// Written from server/API.md and contract.md, not from the table: a code added, renamed or
// moved to another status must be documented and changed here too.
const std::map<std::string, int>& DocumentedStatuses() {
  static const std::map<std::string, int> statuses = {
      // A request's document (proto/README.md): "invalid task: 400".
      {"parse_error", 400},
      {"type_error", 400},
      {"unknown_field", 400},
      {"missing_field", 400},
      {"invalid_value", 400},
      {"mismatch", 400},
      {"too_large", 400},
      {"out_of_range", 400},
      {"unsupported", 400},
      {"protocol_version", 400},
      // The request.
      {"bad_request", 400},
      {"headers_too_large", 431},
      {"payload_too_large", 413},
      {"unauthorized", 401},
      {"forbidden", 403},
      {"not_found", 404},
      {"method_not_allowed", 405},
      {"upgrade_required", 426},
      // What it asks.
      {"conflict", 409},
      {"not_dispatchable", 409},
      {"model", 409},
      {"busy", 409},
      {"idempotency_key_reused", 422},
      {"queue_full", 429},
      // The daemon.
      {"unavailable", 503},
      {"store_failing", 503},
      {"internal", 500},
  };
  return statuses;
}

bool IsSnakeCase(std::string_view name) {
  if (name.empty() || name.front() == '_' || name.back() == '_') return false;
  for (const char c : name) {
    if (!(std::islower(static_cast<unsigned char>(c)) || c == '_')) return false;
  }
  return true;
}

TEST(ErrorStatusTest, EveryCodeHasOneNameAndTheDocumentedStatus) {
  const auto& table = ErrorStatusTable();
  ASSERT_EQ(table.size(), kErrorCodeCount);
  std::set<std::string> names;
  for (std::size_t i = 0; i < kErrorCodeCount; ++i) {
    const ErrorStatus& entry = table[i];
    const auto code = static_cast<ErrorCode>(i);
    const std::string name(entry.name);
    SCOPED_TRACE(name);
    EXPECT_EQ(entry.code, code) << "entry " << i << " is not at its code's place";
    EXPECT_TRUE(IsSnakeCase(name));
    EXPECT_TRUE(names.insert(name).second) << "two codes are named " << name;
    EXPECT_EQ(NameOf(code), entry.name);
    EXPECT_EQ(HttpStatusOf(code), entry.status);
    EXPECT_EQ(ErrorCodeNamed(name), code);
    EXPECT_GE(entry.status, 400);
    EXPECT_LT(entry.status, 600);
    const auto documented = DocumentedStatuses().find(name);
    ASSERT_NE(documented, DocumentedStatuses().end()) << name << " is not documented";
    EXPECT_EQ(entry.status, documented->second);
  }
  // ... and every documented code is in the table.
  for (const auto& [name, status] : DocumentedStatuses()) {
    EXPECT_TRUE(ErrorCodeNamed(name).has_value()) << name << " is documented, not in the table";
  }
  EXPECT_EQ(names.size(), DocumentedStatuses().size());
}

TEST(ErrorStatusTest, ANameOutsideTheTableHasNoCode) {
  for (const char* name : {"", "Not_Found", "not_found ", "solver_failed", "worker_crashed"}) {
    EXPECT_FALSE(ErrorCodeNamed(name).has_value()) << name;
  }
}

TEST(ErrorStatusTest, ErrorResponseAnswersEveryCodeWithItsStatusAndDocument) {
  for (const ErrorStatus& entry : ErrorStatusTable()) {
    const std::string name(entry.name);
    SCOPED_TRACE(name);
    const HttpResponse by_code = ErrorResponse(entry.code, "what went wrong", "/field");
    EXPECT_EQ(by_code.status, entry.status);
    EXPECT_EQ(by_code.content_type, "application/json");
    const json doc = json::parse(by_code.Body());
    EXPECT_EQ(
        doc,
        json({{"error", {{"code", name}, {"message", "what went wrong"}, {"path", "/field"}}}}));
    // A reader's error document, by its code's name: the same answer.
    const HttpResponse by_name = ErrorResponse(proto::Error{name, "what went wrong", "/field"});
    EXPECT_EQ(by_name.status, entry.status);
    EXPECT_EQ(by_name.Body(), by_code.Body());
  }
  EXPECT_FALSE(
      json::parse(ErrorResponse(ErrorCode::kNotFound, "no job x").Body())["error"].contains(
          "path"));
}

TEST(ErrorStatusTest, AReaderCodeOutsideTheTableIsAnInternalErrorNamingIt) {
  const HttpResponse r = ErrorResponse(proto::Error{"solver_failed", "it broke", "/x"});
  EXPECT_EQ(r.status, 500);
  const json error = json::parse(r.Body())["error"];
  EXPECT_EQ(error["code"], "internal");
  EXPECT_NE(error["message"].get<std::string>().find("\"solver_failed\""), std::string::npos);
  EXPECT_NE(error["message"].get<std::string>().find("it broke"), std::string::npos);
  EXPECT_EQ(error["path"], "/x");
}

}  // namespace
}  // namespace springtune::server
