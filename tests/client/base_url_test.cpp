// ParseBaseUrl (base_url.hpp): the forms --server accepts, and for each bad one an error that
// names the bad part.
#include <gtest/gtest.h>

#include <string>

#include "springtune/client/base_url.hpp"

namespace springtune::client {
namespace {

TEST(ClientBaseUrl, ParsesHostAndPort) {
  const Outcome<BaseUrl> url = ParseBaseUrl("http://127.0.0.1:8080");
  ASSERT_TRUE(url.ok()) << url.error().message;
  EXPECT_EQ(url->host, "127.0.0.1");
  EXPECT_EQ(url->port, 8080);
  EXPECT_EQ(url->Authority(), "127.0.0.1:8080");
  EXPECT_EQ(url->ToString(), "http://127.0.0.1:8080");
}

TEST(ClientBaseUrl, AcceptsNamesTrailingSlashUpperCaseSchemeAndDefaultPort) {
  const Outcome<BaseUrl> named = ParseBaseUrl("http://springtune-daemon_1.lab.example:9000/");
  ASSERT_TRUE(named.ok()) << named.error().message;
  EXPECT_EQ(named->host, "springtune-daemon_1.lab.example");
  EXPECT_EQ(named->port, 9000);

  const Outcome<BaseUrl> upper = ParseBaseUrl("HTTP://localhost:1");
  ASSERT_TRUE(upper.ok()) << upper.error().message;
  EXPECT_EQ(upper->port, 1);

  const Outcome<BaseUrl> no_port = ParseBaseUrl("http://localhost");
  ASSERT_TRUE(no_port.ok()) << no_port.error().message;
  EXPECT_EQ(no_port->port, 80);

  const Outcome<BaseUrl> top = ParseBaseUrl("http://h:65535");
  ASSERT_TRUE(top.ok()) << top.error().message;
  EXPECT_EQ(top->port, 65535);
}

TEST(ClientBaseUrl, Ipv6GoesInBrackets) {
  const Outcome<BaseUrl> url = ParseBaseUrl("http://[::1]:8080");
  ASSERT_TRUE(url.ok()) << url.error().message;
  EXPECT_EQ(url->host, "::1");
  EXPECT_EQ(url->port, 8080);
  EXPECT_EQ(url->Authority(), "[::1]:8080");
  EXPECT_EQ(url->ToString(), "http://[::1]:8080");

  const Outcome<BaseUrl> mapped = ParseBaseUrl("http://[::ffff:10.0.0.1]");
  ASSERT_TRUE(mapped.ok()) << mapped.error().message;
  EXPECT_EQ(mapped->host, "::ffff:10.0.0.1");
  EXPECT_EQ(mapped->port, 80);
}

struct BadUrl {
  const char* text;
  const char* names;  // a part of the message that says what is wrong
};

class ClientBaseUrlBad : public ::testing::TestWithParam<BadUrl> {};

TEST_P(ClientBaseUrlBad, IsRefusedNamingTheBadPart) {
  const BadUrl& bad = GetParam();
  const Outcome<BaseUrl> url = ParseBaseUrl(bad.text);
  ASSERT_FALSE(url.ok()) << bad.text;
  EXPECT_EQ(url.error().code, kBadUrl);
  EXPECT_EQ(url.error().http_status, 0);
  EXPECT_NE(url.error().message.find(bad.names), std::string::npos)
      << bad.text << " -> " << url.error().message;
  EXPECT_NE(url.error().message.find('"' + std::string(bad.text) + '"'), std::string::npos)
      << url.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Forms, ClientBaseUrlBad,
    ::testing::Values(BadUrl{"", "empty"}, BadUrl{"127.0.0.1:8080", "scheme http:// is missing"},
                      BadUrl{"https://127.0.0.1:8443", "https is not supported"},
                      BadUrl{"ftp://host:21", "unsupported scheme \"ftp\""},
                      BadUrl{"http://", "host is missing"},
                      BadUrl{"http://:8080", "host is missing"},
                      BadUrl{"http://host:", "port after ':' is missing"},
                      BadUrl{"http://host:0", "port 0 is outside 1..65535"},
                      BadUrl{"http://host:65536", "port 65536 is outside"},
                      BadUrl{"http://host:123456789012345678901", "is outside 1..65535"},
                      BadUrl{"http://host:80a", "port \"80a\" is not a number"},
                      BadUrl{"http://host:-1", "port \"-1\" is not a number"},
                      BadUrl{"http://host:8080/v1", "unexpected \"/v1\" after the port"},
                      BadUrl{"http://host:8080?x=1", "unexpected \"?x=1\""},
                      BadUrl{"http://host:8080#top", "unexpected \"#top\""},
                      BadUrl{"http://user:pw@host:8080", "user info"},
                      BadUrl{"http://ho st:8080", "host \"ho st\" has a ' '"},
                      BadUrl{"http://::1:8080", "an IPv6 address goes in []"},
                      BadUrl{"http://[::1:8080", "lacks its ']'"},
                      BadUrl{"http://[]:8080", "IPv6 address in [] is empty"},
                      BadUrl{"http://[::g]:8080", "IPv6 address \"::g\" has a 'g'"},
                      BadUrl{"http://[::1]8080", "unexpected \"8080\" after the IPv6 address"}));

}  // namespace
}  // namespace springtune::client
