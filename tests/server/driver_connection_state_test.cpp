// The daemon's side of a driver connection (server/src/driver_connection_state.hpp) driven with
// frames alone: no socket, no hub, no thread. Each test feeds frames (and the hub's answer to a
// registration) and checks the actions: what is sent (read back with the protocol's parser),
// registered, delivered, unregistered, closed and logged.
#include "driver_connection_state.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::server {
namespace {

namespace driver = proto::driver;

driver::Hello TestHello(const std::string& name = "arm-1") {
  driver::Hello hello;
  hello.name = name;
  hello.joints = 2;
  hello.actuator = "sea";
  hello.springs = {{10.0, std::nullopt, false}, {10.0, std::nullopt, false}};
  hello.software = "test";
  return hello;
}

std::string Text(const driver::DriverMessage& message) { return driver::Serialize(message); }

driver::Welcome TestWelcome() {
  driver::Welcome welcome;
  welcome.heartbeat_s = 0.5;
  return welcome;
}

template <typename T>
std::vector<T> All(const DriverConnectionActions& actions) {
  std::vector<T> found;
  for (const DriverConnectionAction& action : actions) {
    if (const auto* one = std::get_if<T>(&action)) found.push_back(*one);
  }
  return found;
}

// The one frame sent, as a T, read as the driver reads it.
template <typename T>
std::optional<T> SentOne(const DriverConnectionActions& actions) {
  const std::vector<SendToDriver> sent = All<SendToDriver>(actions);
  EXPECT_EQ(sent.size(), 1U);
  if (sent.size() != 1) return std::nullopt;
  driver::Parsed<driver::DaemonMessage> parsed = driver::ParseDaemonMessage(sent[0].text);
  EXPECT_TRUE(parsed.ok()) << sent[0].text;
  if (!parsed.ok()) return std::nullopt;
  const T* one = std::get_if<T>(&*parsed.message);
  EXPECT_NE(one, nullptr) << sent[0].text;
  if (one == nullptr) return std::nullopt;
  return *one;
}

// The rejection sent, followed by a close (and nothing else for the hub).
std::optional<driver::Rejected> RejectedAndClosed(const DriverConnectionActions& actions) {
  EXPECT_EQ(All<CloseDriverConnection>(actions).size(), 1U);
  EXPECT_TRUE(All<RegisterDriver>(actions).empty());
  EXPECT_TRUE(All<UnregisterDriver>(actions).empty());
  EXPECT_TRUE(All<DeliverToHub>(actions).empty());
  // The rejection is queued before the close, so it goes out first.
  EXPECT_TRUE(!actions.empty() && std::holds_alternative<CloseDriverConnection>(actions.back()));
  return SentOne<driver::Rejected>(actions);
}

class DriverConnectionStateTest : public ::testing::Test {
 protected:
  DriverConnectionState connection;

  void Registered(const std::string& name = "arm-1") {
    const DriverConnectionActions actions = connection.OnText(Text(TestHello(name)));
    ASSERT_EQ(All<RegisterDriver>(actions).size(), 1U);
    const auto welcome =
        SentOne<driver::Welcome>(connection.OnRegistered(std::nullopt, TestWelcome()));
    ASSERT_TRUE(welcome);
  }
};

// ---- the hello ----

TEST_F(DriverConnectionStateTest, HelloIsRegisteredThenWelcomed) {
  DriverConnectionActions actions = connection.OnText(Text(TestHello("arm-7")));
  ASSERT_EQ(actions.size(), 1U);
  const std::vector<RegisterDriver> registers = All<RegisterDriver>(actions);
  ASSERT_EQ(registers.size(), 1U);
  EXPECT_EQ(registers[0].hello.name, "arm-7");
  EXPECT_EQ(registers[0].hello.joints, 2);
  EXPECT_EQ(connection.name(), "");  // not until the hub said yes

  actions = connection.OnRegistered(std::nullopt, TestWelcome());
  const auto welcome = SentOne<driver::Welcome>(actions);
  ASSERT_TRUE(welcome);
  EXPECT_DOUBLE_EQ(welcome->heartbeat_s, 0.5);
  EXPECT_EQ(actions.size(), 1U);
  EXPECT_EQ(connection.name(), "arm-7");
}

TEST_F(DriverConnectionStateTest, FirstMessageThatIsNotAHelloIsRejected) {
  const DriverConnectionActions actions = connection.OnText(Text(driver::Heartbeat{"idle", ""}));
  const auto rejected = RejectedAndClosed(actions);
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "invalid_hello");
  EXPECT_EQ(rejected->reason, "the first message must be a hello");
  EXPECT_TRUE(All<LogMalformedFrame>(actions).empty());  // it parsed: not malformed
  // The rejection is on its way: a hello right behind it is not registered.
  EXPECT_TRUE(connection.OnText(Text(TestHello())).empty());
}

TEST_F(DriverConnectionStateTest, MalformedHelloIsRejectedWithTheParsersReasonAndLogged) {
  driver::Hello hello = TestHello();
  hello.joints = 3;  // springs for 2
  const DriverConnectionActions actions = connection.OnText(Text(hello));
  const auto rejected = RejectedAndClosed(actions);
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "invalid_hello");
  const std::vector<LogMalformedFrame> logged = All<LogMalformedFrame>(actions);
  ASSERT_EQ(logged.size(), 1U);
  EXPECT_EQ(logged[0].driver, "");
  EXPECT_EQ(rejected->reason, logged[0].error.message);
  EXPECT_FALSE(logged[0].error.path.empty());
}

TEST_F(DriverConnectionStateTest, HelloOfAnotherVersionIsRejectedProtocolVersion) {
  driver::Hello hello = TestHello();
  hello.protocol = driver::kProtocolVersion + 1;
  const auto rejected = RejectedAndClosed(connection.OnText(Text(hello)));
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "protocol_version");
}

TEST_F(DriverConnectionStateTest, TextThatIsNotJsonIsRejectedAsAnInvalidHello) {
  const auto rejected = RejectedAndClosed(connection.OnText("hello?"));
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "invalid_hello");
}

TEST_F(DriverConnectionStateTest, BinaryFrameBeforeTheHelloIsRejected) {
  const DriverConnectionActions actions = connection.OnBinary(8);
  const auto rejected = RejectedAndClosed(actions);
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "invalid_hello");
  EXPECT_EQ(rejected->reason, "a binary frame: messages are text frames");
}

TEST_F(DriverConnectionStateTest, HubRejectionIsSentAndTheDriverNeverRegistered) {
  connection.OnText(Text(TestHello("arm-1")));
  DriverConnectionActions actions = connection.OnRegistered(
      driver::Rejected{"duplicate_name", "a driver named \"arm-1\" is connected already"},
      TestWelcome());
  const auto rejected = RejectedAndClosed(actions);
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, "duplicate_name");
  EXPECT_EQ(All<CloseDriverConnection>(actions)[0].reason, rejected->reason);
  EXPECT_EQ(connection.name(), "");
  // Its end is not the registered driver's of that name.
  actions = connection.OnEnded("closed");
  EXPECT_TRUE(actions.empty());
}

TEST_F(DriverConnectionStateTest, RegistrationAnswerWithoutAHelloDoesNothing) {
  EXPECT_TRUE(connection.OnRegistered(std::nullopt, TestWelcome()).empty());
  Registered();
  EXPECT_TRUE(connection.OnRegistered(std::nullopt, TestWelcome()).empty());
}

// ---- after the welcome ----

TEST_F(DriverConnectionStateTest, MessagesAfterTheWelcomeGoToTheHubUnderTheName) {
  Registered("arm-2");
  DriverConnectionActions actions = connection.OnText(Text(driver::Heartbeat{"idle", ""}));
  ASSERT_EQ(actions.size(), 1U);
  std::vector<DeliverToHub> delivered = All<DeliverToHub>(actions);
  ASSERT_EQ(delivered.size(), 1U);
  EXPECT_EQ(delivered[0].name, "arm-2");
  EXPECT_TRUE(std::holds_alternative<driver::Heartbeat>(delivered[0].message));
  // A second hello is the hub's to ignore: it parses, so it is no protocol break here.
  actions = connection.OnText(Text(TestHello("arm-2")));
  delivered = All<DeliverToHub>(actions);
  ASSERT_EQ(delivered.size(), 1U);
  EXPECT_TRUE(std::holds_alternative<driver::Hello>(delivered[0].message));
  EXPECT_TRUE(All<RegisterDriver>(actions).empty());
}

TEST_F(DriverConnectionStateTest, MalformedMessageAfterTheWelcomeDropsTheDriverAtOnce) {
  Registered("arm-3");
  DriverConnectionActions actions =
      connection.OnText(R"({"type": "heartbeat", "state": "dancing"})");
  const std::vector<LogMalformedFrame> logged = All<LogMalformedFrame>(actions);
  ASSERT_EQ(logged.size(), 1U);
  EXPECT_EQ(logged[0].driver, "arm-3");
  const std::vector<UnregisterDriver> left = All<UnregisterDriver>(actions);
  ASSERT_EQ(left.size(), 1U);
  EXPECT_EQ(left[0].name, "arm-3");
  EXPECT_EQ(left[0].why, "it broke the protocol: " + logged[0].error.message);
  ASSERT_EQ(All<CloseDriverConnection>(actions).size(), 1U);
  EXPECT_EQ(All<CloseDriverConnection>(actions)[0].reason, "protocol error");
  EXPECT_TRUE(All<SendToDriver>(actions).empty());  // no rejection after a welcome
  EXPECT_TRUE(All<DeliverToHub>(actions).empty());
  // Out of the hub once: the connection's end does not unregister it again.
  EXPECT_TRUE(connection.OnEnded("closed").empty());
}

TEST_F(DriverConnectionStateTest, BinaryFrameAfterTheWelcomeDropsTheDriver) {
  Registered("arm-4");
  const DriverConnectionActions actions = connection.OnBinary(100);
  const std::vector<UnregisterDriver> left = All<UnregisterDriver>(actions);
  ASSERT_EQ(left.size(), 1U);
  EXPECT_EQ(left[0].why, "it broke the protocol: a binary frame: messages are text frames");
  EXPECT_EQ(All<CloseDriverConnection>(actions).size(), 1U);
}

TEST_F(DriverConnectionStateTest, FramesAfterTheCloseIsDecidedAreNotAnswered) {
  RejectedAndClosed(connection.OnText("not json"));
  // Not even a valid hello registers once the rejection is on its way.
  EXPECT_TRUE(connection.OnText(Text(TestHello())).empty());
  EXPECT_TRUE(connection.OnBinary(4).empty());
}

TEST_F(DriverConnectionStateTest, FramesAfterAProtocolBreakAreNotDelivered) {
  Registered();
  connection.OnBinary(1);
  EXPECT_TRUE(connection.OnText(Text(driver::Heartbeat{"idle", ""})).empty());
}

// ---- the end ----

TEST_F(DriverConnectionStateTest, EndOfARegisteredDriversConnectionUnregistersItOnce) {
  Registered("arm-5");
  DriverConnectionActions actions = connection.OnEnded("connection reset by peer");
  const std::vector<UnregisterDriver> left = All<UnregisterDriver>(actions);
  ASSERT_EQ(left.size(), 1U);
  EXPECT_EQ(left[0].name, "arm-5");
  EXPECT_EQ(left[0].why, "connection reset by peer");
  EXPECT_TRUE(connection.OnEnded("closed").empty());
  EXPECT_TRUE(connection.OnText(Text(driver::Heartbeat{"idle", ""})).empty());
}

TEST_F(DriverConnectionStateTest, EndBeforeTheHelloHasNoDriverToUnregister) {
  EXPECT_TRUE(connection.OnEnded("upgrade failed: eof").empty());
  EXPECT_TRUE(connection.OnText(Text(TestHello())).empty());
}

}  // namespace
}  // namespace springtune::server
