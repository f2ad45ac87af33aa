// The driver's options (driver_options.hpp): each bad field named; the URL forms taken and
// refused; the token from the environment. The back-off sequence (reconnect_backoff.hpp) and
// the telemetry batcher (telemetry_batcher.hpp), which need no connection either.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "sdk_test_arm.hpp"
#include "springtune/drivers/driver_options.hpp"
#include "springtune/drivers/reconnect_backoff.hpp"
#include "springtune/drivers/telemetry_batcher.hpp"

namespace springtune::drivers::testing {
namespace {

DriverOptions Valid() {
  DriverOptions options;
  options.server = "http://127.0.0.1:8080";
  options.token = "secret";
  options.name = "arm-1";
  return options;
}

// The field Validate() blames: what comes before the first ':'.
std::string Blamed(const DriverOptions& options) {
  const std::string error = options.Validate();
  return error.substr(0, error.find(':'));
}

TEST(DriverOptionsTest, AcceptsTheUsualForms) {
  for (const char* url : {"http://127.0.0.1:8080", "http://127.0.0.1:8080/", "HTTP://daemon",
                          "http://springtuned_1:80", "http://[::1]:8080"}) {
    DriverOptions options = Valid();
    options.server = url;
    EXPECT_EQ(options.Validate(), "") << url;
  }
}

TEST(DriverOptionsTest, RefusesBadUrlsNamingTheServer) {
  for (const char* url :
       {"", "127.0.0.1:8080", "https://host:443", "ws://host:1",
        "http://host:8080/v1/drivers/connect", "http://user@host:1", "http://host:0",
        "http://host:99999", "http://host:80a", "http://:80", "http://[::1", "http://ho st:1"}) {
    DriverOptions options = Valid();
    options.server = url;
    EXPECT_EQ(Blamed(options), "server") << url << ": " << options.Validate();
  }
  DriverOptions https = Valid();
  https.server = "https://host";
  EXPECT_NE(https.Validate().find("https is not supported"), std::string::npos);
}

TEST(DriverOptionsTest, RefusesBadTokensAndNames) {
  DriverOptions options = Valid();
  options.token = "";
  EXPECT_EQ(options.Validate(), "");  // an open daemon (loopback, no token file) needs none
  options.token = "two words";
  EXPECT_EQ(Blamed(options), "token");
  options.token = "line\r\nX-Injected: 1";
  EXPECT_EQ(Blamed(options), "token");

  options = Valid();
  for (const std::string& name :
       {std::string(), std::string("arm 1"), std::string("arm/1"), std::string(65, 'a')}) {
    options.name = name;
    EXPECT_EQ(Blamed(options), "name") << name;
  }
  options.name = std::string(64, 'a');
  EXPECT_EQ(options.Validate(), "");
}

TEST(DriverOptionsTest, RefusesBadBackOffAndTimeouts) {
  DriverOptions options = Valid();
  options.backoff.initial_s = 0.0;
  EXPECT_EQ(Blamed(options), "backoff.initial_s");
  options = Valid();
  options.backoff.factor = 0.5;
  EXPECT_EQ(Blamed(options), "backoff.factor");
  options = Valid();
  options.backoff.max_s = 0.1;
  EXPECT_EQ(Blamed(options), "backoff.max_s");
  options = Valid();
  options.backoff.jitter = 1.0;
  EXPECT_EQ(Blamed(options), "backoff.jitter");
  options = Valid();
  options.welcome_timeout_s = -1.0;
  EXPECT_EQ(Blamed(options), "welcome_timeout_s");
  options = Valid();
  options.connect_timeout_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(Blamed(options), "connect_timeout_s");
  options = Valid();
  options.max_message_bytes = 10;
  EXPECT_EQ(Blamed(options), "max_message_bytes");
}

TEST(DriverOptionsTest, TheTokenDefaultsToTheEnvironment) {
  ASSERT_EQ(setenv("SPRINGTUNE_TOKEN", "from-env", 1), 0);
  EXPECT_EQ(DriverOptions().token, "from-env");
  ASSERT_EQ(unsetenv("SPRINGTUNE_TOKEN"), 0);
  EXPECT_EQ(DriverOptions().token, "");
}

TEST(ReconnectBackoffTest, DefaultsAreHalfASecondDoublingToTen) {
  BackoffOptions options;
  EXPECT_EQ(options.initial_s, 0.5);
  EXPECT_EQ(options.factor, 2.0);
  EXPECT_EQ(options.max_s, 10.0);
  options.jitter = 0.0;
  ReconnectBackoff backoff(options);
  std::vector<double> delays;
  delays.reserve(8);
  for (int k = 0; k < 8; ++k) delays.push_back(backoff.Next());
  EXPECT_EQ(delays, (std::vector<double>{0.5, 1.0, 2.0, 4.0, 8.0, 10.0, 10.0, 10.0}));
  backoff.Reset();
  EXPECT_EQ(backoff.Next(), 0.5);
}

TEST(ReconnectBackoffTest, JitterOnlyShortensAndSpreads) {
  BackoffOptions options;
  options.jitter = 0.2;
  ReconnectBackoff backoff(options, 42);
  double low = 1e9;
  double high = 0.0;
  for (int k = 0; k < 1000; ++k) {
    if (k % 10 == 0) backoff.Reset();
    const double ceiling = backoff.Ceiling();
    const double delay = backoff.Next();
    EXPECT_LE(delay, ceiling);
    EXPECT_GE(delay, 0.8 * ceiling);
    if (ceiling == 10.0) {
      low = std::min(low, delay);
      high = std::max(high, delay);
    }
  }
  EXPECT_LT(low, 8.2);  // spread over the interval, not stuck at one end
  EXPECT_GT(high, 9.8);
  // A long outage does not overflow the sequence.
  for (int k = 0; k < 5000; ++k) backoff.Next();
  EXPECT_EQ(backoff.Ceiling(), 10.0);
}

class RecordingSink : public TelemetrySink {
 public:
  bool Push(driver::Telemetry batch) override {
    batches.push_back(std::move(batch));
    return accept;
  }
  std::vector<driver::Telemetry> batches;
  bool accept = true;
};

TEST(TelemetryBatcherTest, SendsFullBatchesAndTheRemainderOnFlush) {
  RecordingSink sink;
  TelemetryBatcher batcher(sink, 2, 3);
  for (int i = 0; i < 7; ++i) {
    const double x = i;
    EXPECT_TRUE(batcher.Add(0.01 * i, {x, -x}, {2 * x, -2 * x}, {0.1, 0.2}));
  }
  ASSERT_EQ(sink.batches.size(), 2U);
  EXPECT_EQ(batcher.buffered(), 1U);
  EXPECT_TRUE(batcher.Flush());
  ASSERT_EQ(sink.batches.size(), 3U);
  EXPECT_TRUE(batcher.Flush());  // nothing left
  EXPECT_EQ(sink.batches.size(), 3U);

  const driver::Telemetry& second = sink.batches[1];
  EXPECT_EQ(second.t, (std::vector<double>{0.03, 0.04, 0.05}));
  ASSERT_EQ(second.q.size(), 2U);
  EXPECT_EQ(second.q[1], (std::vector<double>{-3.0, -4.0, -5.0}));
  EXPECT_EQ(second.theta[0], (std::vector<double>{6.0, 8.0, 10.0}));
  EXPECT_EQ(sink.batches[2].t.size(), 1U);
}

TEST(TelemetryBatcherTest, RefusesSamplesOfTheWrongSizeAndReportsAFailedPush) {
  RecordingSink sink;
  TelemetryBatcher batcher(sink, 2, 1);
  EXPECT_FALSE(batcher.Add(0.0, {1.0}, {1.0, 2.0}, {0.0, 0.0}));
  EXPECT_EQ(batcher.buffered(), 0U);
  EXPECT_TRUE(sink.batches.empty());
  sink.accept = false;
  EXPECT_FALSE(batcher.Add(0.0, {1.0, 2.0}, {1.0, 2.0}, {0.0, 0.0}));
}

}  // namespace
}  // namespace springtune::drivers::testing
