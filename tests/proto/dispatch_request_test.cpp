// The body of POST /v1/jobs/{id}/dispatch, read by ReadDispatchRequest (driver_protocol.hpp):
// its defaults, every member, the bounds of `cycles` (kMaxCycles, the one definition the
// protocol's dispatch message uses too) and the error of each kind of bad body.
#include <gtest/gtest.h>

#include <string>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::proto::driver {
namespace {

TEST(DispatchRequestTest, TheDriverAloneTakesOneCycleOfTheOptimalSprings) {
  const auto r = ReadDispatchRequest(R"({"driver": "arm-1"})");
  ASSERT_TRUE(r.ok()) << r.error->message;
  EXPECT_EQ(r.message->driver, "arm-1");
  EXPECT_EQ(r.message->cycles, 1);
  EXPECT_EQ(r.message->springs.set, "optimal");
  EXPECT_TRUE(r.message->springs.custom.empty());
}

TEST(DispatchRequestTest, EveryMemberIsRead) {
  const auto named =
      ReadDispatchRequest(R"({"driver": "bench", "cycles": 12, "springs": "rigid"})");
  ASSERT_TRUE(named.ok()) << named.error->message;
  EXPECT_EQ(named.message->driver, "bench");
  EXPECT_EQ(named.message->cycles, 12);
  EXPECT_EQ(named.message->springs.set, "rigid");
  const auto custom = ReadDispatchRequest(R"({"springs": [0.1, null], "driver": "b"})");
  ASSERT_TRUE(custom.ok()) << custom.error->message;
  EXPECT_EQ(custom.message->springs.set, "custom");
  ASSERT_EQ(custom.message->springs.custom.size(), 2u);
  EXPECT_DOUBLE_EQ(custom.message->springs.custom[0].stiffness, 0.1);
  EXPECT_TRUE(custom.message->springs.custom[1].rigid);
}

TEST(DispatchRequestTest, CyclesRunFromOneToTheProtocolsMaximum) {
  auto cycles = [](const std::string& n) {
    return ReadDispatchRequest(R"({"driver": "a", "cycles": )" + n + "}");
  };
  EXPECT_EQ(cycles("1").message->cycles, 1);
  EXPECT_EQ(cycles(std::to_string(kMaxCycles)).message->cycles, kMaxCycles);
  EXPECT_EQ(cycles("7.0").message->cycles, 7);  // an integer may be written 7.0, as in a task
  for (const std::string& bad :
       {std::string("0"), std::string("-1"), std::to_string(kMaxCycles + 1)}) {
    const auto r = cycles(bad);
    ASSERT_FALSE(r.ok()) << bad;
    EXPECT_EQ(r.error->code, "invalid_value") << bad;
    EXPECT_EQ(r.error->path, "/cycles") << bad;
    EXPECT_NE(r.error->message.find(std::to_string(kMaxCycles)), std::string::npos)
        << r.error->message;
  }
}

TEST(DispatchRequestTest, EachBadBodyNamesItsCodeAndField) {
  struct Case {
    const char* body;
    const char* code;
    const char* path;
  };
  for (const Case& c : {
           Case{"{", "parse_error", ""},
           Case{"", "parse_error", ""},
           Case{"\"arm-1\"", "parse_error", ""},
           Case{R"({"driver": "a", "drivers": 1})", "unknown_field", "/drivers"},
           Case{R"({"cycles": 1})", "missing_field", "/driver"},
           Case{R"({"driver": ["a"]})", "type_error", "/driver"},
           Case{R"({"driver": ""})", "type_error", "/driver"},
           Case{R"({"driver": "a", "cycles": 1.5})", "type_error", "/cycles"},
           Case{R"({"driver": "a", "cycles": true})", "type_error", "/cycles"},
           Case{R"({"driver": "a", "springs": "soft"})", "invalid_value", "/springs"},
           Case{R"({"driver": "a", "springs": []})", "invalid_value", "/springs"},
           Case{R"({"driver": "a", "springs": [{"stiffness": 1, "x": 0}]})", "unknown_field",
                "/springs/0/x"},
       }) {
    const auto r = ReadDispatchRequest(c.body);
    ASSERT_FALSE(r.ok()) << c.body;
    EXPECT_EQ(r.error->code, c.code) << c.body << ": " << r.error->message;
    EXPECT_EQ(r.error->path, c.path) << c.body << ": " << r.error->message;
    if (*c.path != '\0') {
      EXPECT_EQ(r.error->message.rfind(c.path, 0), 0u) << r.error->message;
    }
  }
}

TEST(DispatchRequestTest, AnUnknownMemberIsReportedBeforeAMissingDriver) {
  const auto r = ReadDispatchRequest(R"({"drvier": "a"})");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error->code, "unknown_field");
  EXPECT_NE(r.error->message.find("did you mean \"driver\""), std::string::npos)
      << r.error->message;
}

}  // namespace
}  // namespace springtune::proto::driver
