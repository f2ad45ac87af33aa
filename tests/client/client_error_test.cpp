// ErrorFromResponse (outcome.hpp): the server's error document is taken as it is; anything else
// becomes http_error with the status and the start of the body; and Outcome holds either.
#include <gtest/gtest.h>

#include <string>

#include "springtune/client/outcome.hpp"

namespace springtune::client {
namespace {

constexpr const char* kServer = "http://127.0.0.1:8080";

TEST(ClientErrorDecoding, TakesTheErrorDocumentAsItIs) {
  const ClientError e = ErrorFromResponse(
      400, "Bad Request",
      R"({"error": {"code": "invalid_value", "message": "/robot/links/1/mass: expected a mass >= 0 kg, got -0.2", "path": "/robot/links/1/mass"}})",
      kServer, "POST /v1/jobs");
  EXPECT_EQ(e.http_status, 400);
  EXPECT_EQ(e.code, "invalid_value");
  EXPECT_EQ(e.message, "/robot/links/1/mass: expected a mass >= 0 kg, got -0.2");
  EXPECT_EQ(e.path, "/robot/links/1/mass");
}

TEST(ClientErrorDecoding, PathIsOptional) {
  const ClientError e = ErrorFromResponse(
      404, "Not Found", R"({"error": {"code": "not_found", "message": "no job x"}})", kServer,
      "GET /v1/jobs/x");
  EXPECT_EQ(e.http_status, 404);
  EXPECT_EQ(e.code, "not_found");
  EXPECT_EQ(e.message, "no job x");
  EXPECT_EQ(e.path, "");
}

TEST(ClientErrorDecoding, DocumentWithoutCodeOrMessageGetsOnesNamingTheCall) {
  const ClientError e =
      ErrorFromResponse(409, "Conflict", R"({"error": {"path": 5}})", kServer, "DELETE /v1/jobs/x");
  EXPECT_EQ(e.code, kHttpError);
  EXPECT_EQ(e.path, "");  // not a string: left out
  EXPECT_NE(e.message.find("409 Conflict"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("DELETE /v1/jobs/x"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find(kServer), std::string::npos) << e.message;
}

TEST(ClientErrorDecoding, BodyThatIsNoErrorDocumentIsAnHttpError) {
  for (const char* body : {"", "<html><body>502 Bad Gateway</body></html>", "[1, 2]",
                           R"({"status": "draining"})", R"({"error": "oops"})", "{"}) {
    const ClientError e = ErrorFromResponse(502, "Bad Gateway", body, kServer, "GET /healthz");
    EXPECT_EQ(e.http_status, 502) << body;
    EXPECT_EQ(e.code, kHttpError) << body;
    EXPECT_NE(e.message.find("http://127.0.0.1:8080 answered 502 Bad Gateway to GET /healthz"),
              std::string::npos)
        << e.message;
    EXPECT_NE(e.message.find(body), std::string::npos) << e.message;
  }
}

TEST(ClientErrorDecoding, LongOrBinaryBodiesAreCutAndMadePrintable) {
  const std::string body = "line one\nline\x01two" + std::string(1000, 'x');
  const ClientError e = ErrorFromResponse(500, "", body, kServer, "GET /metrics");
  EXPECT_EQ(e.code, kHttpError);
  EXPECT_NE(e.message.find("answered 500 to GET /metrics"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("line one line two"), std::string::npos) << e.message;
  EXPECT_EQ(e.message.find('\n'), std::string::npos);
  EXPECT_LT(e.message.size(), 400u);
  EXPECT_EQ(e.message.substr(e.message.size() - 3), "...");
}

TEST(ClientOutcome, HoldsTheValueOrTheError) {
  const Outcome<int> value = 3;
  ASSERT_TRUE(value.ok());
  EXPECT_TRUE(static_cast<bool>(value));
  EXPECT_EQ(*value, 3);

  const Outcome<int> error = ClientError{0, kTimeout, "late", ""};
  ASSERT_FALSE(error.ok());
  EXPECT_EQ(error.error().code, kTimeout);
  EXPECT_THROW((void)error.value(), std::bad_variant_access);

  Outcome<std::string> text = std::string("moved");
  const std::string taken = std::move(text).value();
  EXPECT_EQ(taken, "moved");
}

}  // namespace
}  // namespace springtune::client
