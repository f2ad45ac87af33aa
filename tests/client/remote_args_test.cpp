// ParseRemoteArgs (remote_commands.hpp): the daemon commands' arguments and options, their
// defaults from the environment, and a message for each kind of bad usage.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "remote_commands.hpp"

namespace springtune::client {
namespace {

std::optional<RemoteArgs> Parse(const std::vector<std::string>& args, std::string* why,
                                const std::string& server = "", const std::string& token = "") {
  return ParseRemoteArgs(args, server, token, why);
}

TEST(ClientRemoteArgs, SubmitWithEveryOption) {
  std::string why;
  const auto a = Parse({"submit", "task.json", "--wait", "--idempotency-key", "k-1", "--server",
                        "http://h:1", "--token=t0k"},
                       &why);
  ASSERT_TRUE(a) << why;
  EXPECT_EQ(a->command, "submit");
  EXPECT_EQ(a->operand, "task.json");
  EXPECT_TRUE(a->wait);
  EXPECT_EQ(a->idempotency_key, "k-1");
  EXPECT_EQ(a->server, "http://h:1");
  EXPECT_EQ(a->token, "t0k");
}

TEST(ClientRemoteArgs, DashIsStandardInputAndOptionsMayComeFirst) {
  std::string why;
  const auto a = Parse({"submit", "--wait", "-"}, &why);
  ASSERT_TRUE(a) << why;
  EXPECT_EQ(a->operand, "-");
  EXPECT_TRUE(a->wait);
}

TEST(ClientRemoteArgs, DefaultsComeFromTheCallerElseLoopback) {
  std::string why;
  const auto from_env = Parse({"status", "abc"}, &why, "http://env:2", "envtoken");
  ASSERT_TRUE(from_env) << why;
  EXPECT_EQ(from_env->server, "http://env:2");
  EXPECT_EQ(from_env->token, "envtoken");
  EXPECT_EQ(from_env->operand, "abc");

  const auto built_in = Parse({"health"}, &why);
  ASSERT_TRUE(built_in) << why;
  EXPECT_EQ(built_in->server, "http://127.0.0.1:8080");
  EXPECT_EQ(built_in->token, "");

  const auto overridden = Parse({"health", "--server", "http://x:3"}, &why, "http://env:2");
  ASSERT_TRUE(overridden) << why;
  EXPECT_EQ(overridden->server, "http://x:3");
}

TEST(ClientRemoteArgs, ListPaging) {
  std::string why;
  const auto a = Parse({"list", "--limit", "20", "--before=j9"}, &why);
  ASSERT_TRUE(a) << why;
  EXPECT_EQ(a->limit, 20);
  EXPECT_EQ(a->before, "j9");
  const auto plain = Parse({"list"}, &why);
  ASSERT_TRUE(plain) << why;
  EXPECT_EQ(plain->limit, 0);
  EXPECT_EQ(plain->before, "");
}

TEST(ClientRemoteArgs, HelpWinsOverMissingOperands) {
  std::string why;
  const auto a = Parse({"result", "--help"}, &why);
  ASSERT_TRUE(a) << why;
  EXPECT_TRUE(a->help);
}

struct BadUsage {
  std::vector<std::string> args;
  const char* names;
};

class ClientRemoteArgsBad : public ::testing::TestWithParam<BadUsage> {};

TEST_P(ClientRemoteArgsBad, SaysWhatIsWrong) {
  std::string why;
  EXPECT_FALSE(Parse(GetParam().args, &why));
  EXPECT_NE(why.find(GetParam().names), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(
    Forms, ClientRemoteArgsBad,
    ::testing::Values(
        BadUsage{{"submit"}, "submit takes exactly one task file"},
        BadUsage{{"submit", "a.json", "b.json"}, "submit takes exactly one task file"},
        BadUsage{{"status"}, "status takes exactly one job id"},
        BadUsage{{"cancel", "a", "b"}, "cancel takes exactly one job id"},
        BadUsage{{"watch"}, "watch takes exactly one job id"},
        BadUsage{{"list", "extra"}, "list takes no arguments"},
        BadUsage{{"health", "x"}, "health takes no arguments"},
        BadUsage{{"status", "a", "--wait"}, "unknown option \"--wait\" of status"},
        BadUsage{{"submit", "a.json", "--limit", "3"}, "unknown option \"--limit\" of submit"},
        BadUsage{{"submit", "a.json", "--fast"}, "unknown option \"--fast\""},
        BadUsage{{"submit", "a.json", "--wait=yes"}, "--wait takes no value"},
        BadUsage{{"submit", "a.json", "--server"}, "--server needs a value"},
        BadUsage{{"submit", "a.json", "--idempotency-key="}, "needs a non-empty key"},
        BadUsage{{"list", "--limit", "0"}, "--limit needs a positive integer, got \"0\""},
        BadUsage{{"list", "--limit", "ten"}, "got \"ten\""},
        BadUsage{{"list", "--limit", "5x"}, "got \"5x\""},
        BadUsage{{"list", "--limit", "99999999999"}, "got \"99999999999\""},
        BadUsage{{"list", "--before", ""}, "--before needs a job id"}));

}  // namespace
}  // namespace springtune::client
