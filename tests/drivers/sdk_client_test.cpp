// DriverClient against the fake daemon (sdk_fake_daemon.hpp) over loopback: the flow of
// driver_client.hpp step by step — hello first, heartbeats at the welcome's interval, a
// dispatch accepted with telemetry and a report or refused with the protocol's code, the
// fatal rejections, reconnects with a measured back-off, bad input ignored, Stop() prompt.
#include <gtest/gtest.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "sdk_fake_daemon.hpp"
#include "sdk_test_arm.hpp"
#include "springtune/drivers/driver_client.hpp"

namespace springtune::drivers::testing {
namespace {

using namespace std::chrono_literals;
using driver::Accepted;
using driver::Failed;
using driver::Heartbeat;
using driver::Hello;
using driver::Refused;
using driver::Report;
using driver::Telemetry;

// Generous: other builds share the machine.
constexpr std::chrono::milliseconds kWait = 10s;

double SecondsBetween(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

DriverOptions OptionsFor(const FakeDaemon& daemon) {
  DriverOptions options;
  options.server = daemon.url();
  options.token = "driver-secret";
  options.name = "arm-1";
  options.backoff.initial_s = 0.1;
  options.backoff.max_s = 0.4;
  options.backoff.jitter = 0.2;
  return options;
}

// Waits for the hello and the welcome of connection `connection` (the SDK's kConnected event).
void ExpectConnected(RunningClient& client, int nth = 1) {
  ASSERT_TRUE(client.WaitForEvent(DriverEventKind::kConnected, kWait, nth))
      << "no welcome reached the driver";
}

TEST(DriverClientTest, SendsTheHelloFirstWithTheArmsDescription) {
  FakeDaemon daemon;
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  const std::vector<Received> messages = daemon.Messages();
  ASSERT_FALSE(messages.empty());
  const Hello* hello = messages.front().As<Hello>();
  ASSERT_NE(hello, nullptr) << "first message: " << messages.front().text;
  EXPECT_EQ(hello->name, "arm-1");  // the options' name, not the arm's
  EXPECT_EQ(hello->protocol, driver::kProtocolVersion);
  EXPECT_EQ(hello->joints, 2);
  EXPECT_EQ(hello->actuator, "sea");
  ASSERT_EQ(hello->springs.size(), 2U);
  EXPECT_DOUBLE_EQ(hello->springs[1].stiffness, 10.0);
  ASSERT_EQ(hello->limits.size(), 2U);
  EXPECT_DOUBLE_EQ(*hello->limits[0].torque, 20.0);
  EXPECT_DOUBLE_EQ(hello->spring_tolerance, 0.1);
  EXPECT_EQ(hello->software, "sdk-test-arm");

  const std::vector<ConnectionInfo> connections = daemon.Connections();
  ASSERT_EQ(connections.size(), 1U);
  EXPECT_EQ(connections[0].authorization, "Bearer driver-secret");
  EXPECT_EQ(connections[0].status, 101);
}

TEST(DriverClientTest, SendsHeartbeatsAtTheWelcomesInterval) {
  FakeDaemonOptions options;
  options.heartbeat_s = 0.1;
  FakeDaemon daemon(options);
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  std::vector<Clock::time_point> beats;
  std::size_t from = 0;
  for (int k = 0; k < 6; ++k) {
    std::size_t index = 0;
    const auto beat = daemon.WaitForType<Heartbeat>(kWait, from, &index);
    ASSERT_TRUE(beat) << "heartbeat " << k << " did not come";
    EXPECT_EQ(beat->As<Heartbeat>()->state, "idle");
    EXPECT_TRUE(beat->As<Heartbeat>()->execution.empty());
    beats.push_back(beat->at);
    from = index + 1;
  }
  // Fixed-rate timer: the mean interval is the welcome's; single gaps may jitter under load.
  const double mean = SecondsBetween(beats.front(), beats.back()) / 5.0;
  EXPECT_NEAR(mean, 0.1, 0.03);
  for (std::size_t k = 1; k < beats.size(); ++k) {
    EXPECT_GT(SecondsBetween(beats[k - 1], beats[k]), 0.04) << "gap " << k;
    EXPECT_LT(SecondsBetween(beats[k - 1], beats[k]), 0.3) << "gap " << k;
  }
}

TEST(DriverClientTest, RunsAMatchingDispatchWithTelemetryAndAReport) {
  FakeDaemonOptions options;
  options.heartbeat_s = 0.05;
  FakeDaemon daemon(options);
  TestArm arm;
  arm.batches = 5;
  arm.batch_interval = 60ms;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  driver::Dispatch dispatch = TestDispatch("exec-1", 2, 10.5);  // 4.8 % off: within 10 %
  daemon.Send(dispatch);

  std::size_t accepted_at = 0;
  const auto accepted = daemon.WaitForType<Accepted>(kWait, 0, &accepted_at);
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->As<Accepted>()->execution, "exec-1");
  ASSERT_EQ(accepted->As<Accepted>()->stiffness_mismatch.size(), 2U);
  EXPECT_NEAR(accepted->As<Accepted>()->stiffness_mismatch[0], std::abs(10.0 / 10.5 - 1.0), 1e-12);

  std::size_t report_at = 0;
  const auto report = daemon.WaitForType<Report>(kWait, accepted_at, &report_at);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->As<Report>()->execution, "exec-1");
  EXPECT_EQ(report->As<Report>()->cycles, 2);
  EXPECT_DOUBLE_EQ(report->As<Report>()->measured["J1"].get<double>(), 1.6);

  // Telemetry between the two, all of this execution; heartbeats said "running" meanwhile.
  const std::vector<Received> messages = daemon.Messages();
  int batches = 0;
  int running = 0;
  std::size_t samples = 0;
  for (std::size_t i = 0; i < messages.size(); ++i) {
    if (const Telemetry* t = messages[i].As<Telemetry>()) {
      EXPECT_GT(i, accepted_at);
      EXPECT_LT(i, report_at);
      EXPECT_EQ(t->execution, "exec-1");
      ++batches;
      samples += t->t.size();
    }
    if (const Heartbeat* h = messages[i].As<Heartbeat>()) {
      if (i > accepted_at && i < report_at) {
        EXPECT_EQ(h->state, "running");
        EXPECT_EQ(h->execution, "exec-1");
        ++running;
      } else {
        EXPECT_EQ(h->state, "idle");
      }
    }
  }
  EXPECT_EQ(batches, 5);
  EXPECT_EQ(samples, 50U);
  EXPECT_GE(running, 1);
  EXPECT_TRUE(client.WaitForEvent(DriverEventKind::kDispatchAccepted, kWait));
  EXPECT_TRUE(client.WaitForEvent(DriverEventKind::kExecutionFinished, kWait));

  // Idle again afterwards.
  const auto idle = daemon.WaitFor(
      [](const Received& r) { return r.As<Heartbeat>() && r.As<Heartbeat>()->state == "idle"; },
      kWait, report_at);
  EXPECT_TRUE(idle);
}

TEST(DriverClientTest, RefusesAJointCountMismatch) {
  FakeDaemon daemon;
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-3j", 3));
  const auto refused = daemon.WaitForType<Refused>(kWait);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->As<Refused>()->execution, "exec-3j");
  EXPECT_EQ(refused->As<Refused>()->code, "joint_count");
  EXPECT_NE(refused->As<Refused>()->reason.find("3 joints"), std::string::npos)
      << refused->As<Refused>()->reason;
  EXPECT_EQ(arm.runs, 0);
  const auto event = client.WaitForEvent(DriverEventKind::kDispatchRefused, kWait);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->code, "joint_count");
}

TEST(DriverClientTest, RefusesSpringsOutOfTolerance) {
  FakeDaemon daemon;
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-k", 2, 20.0));  // installed 10: 50 % off
  const auto refused = daemon.WaitForType<Refused>(kWait);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->As<Refused>()->code, "springs");
  EXPECT_NE(refused->As<Refused>()->reason.find("joint 1 has"), std::string::npos)
      << refused->As<Refused>()->reason;
  EXPECT_EQ(arm.runs, 0);
  EXPECT_EQ(arm.set_springs_calls(), 0);  // a fixed arm is never asked to set them
}

TEST(DriverClientTest, AnAdjustableArmSetsItsSpringsAndAccepts) {
  FakeDaemon daemon;
  TestArm arm;
  arm.SetAdjustable(true);
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-adj", 2, 20.0));
  const auto accepted = daemon.WaitForType<Accepted>(kWait);
  ASSERT_TRUE(accepted) << (daemon.Messages().empty() ? "" : daemon.Messages().back().text);
  EXPECT_EQ(arm.set_springs_calls(), 1);
  ASSERT_EQ(arm.last_set().size(), 2U);
  EXPECT_DOUBLE_EQ(arm.last_set()[0].stiffness, 20.0);
  // Read back through Describe(): the springs are now the dispatch's.
  EXPECT_EQ(accepted->As<Accepted>()->stiffness_mismatch, (std::vector<double>{0.0, 0.0}));
  EXPECT_TRUE(daemon.WaitForType<Report>(kWait));
}

TEST(DriverClientTest, AnAdjustableArmThatCannotSetItsSpringsRefuses) {
  FakeDaemon daemon;
  TestArm arm;
  arm.SetAdjustable(true);
  arm.can_set_springs = false;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-adj", 2, 20.0));
  const auto refused = daemon.WaitForType<Refused>(kWait);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->As<Refused>()->code, "springs");
  EXPECT_EQ(arm.runs, 0);
}

TEST(DriverClientTest, RefusesASecondDispatchWhileRunningAsBusy) {
  FakeDaemon daemon;
  TestArm arm;
  arm.hold_until_stop = true;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-a"));
  ASSERT_TRUE(daemon.WaitForType<Accepted>(kWait));
  daemon.Send(TestDispatch("exec-b"));
  const auto refused = daemon.WaitForType<Refused>(kWait);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->As<Refused>()->execution, "exec-b");
  EXPECT_EQ(refused->As<Refused>()->code, "busy");
  EXPECT_NE(refused->As<Refused>()->reason.find("exec-a"), std::string::npos);
  EXPECT_EQ(arm.runs, 1);
}

TEST(DriverClientTest, AnAbortStopsTheArmAndSendsNothingMoreForIt) {
  FakeDaemonOptions daemon_options;
  daemon_options.heartbeat_s = 0.05;
  FakeDaemon daemon(daemon_options);
  TestArm arm;
  arm.hold_until_stop = true;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-x"));
  ASSERT_TRUE(daemon.WaitForType<Accepted>(kWait));
  daemon.Send(driver::Abort{"exec-other", "not this one"});  // ignored
  daemon.Send(driver::Abort{"exec-x", "operator pressed abort"});
  const auto stopped = client.WaitForEvent(DriverEventKind::kExecutionStopped, kWait);
  ASSERT_TRUE(stopped);
  EXPECT_NE(stopped->message.find("operator pressed abort"), std::string::npos) << stopped->message;
  EXPECT_TRUE(arm.saw_stop);
  EXPECT_GE(client.CountEvents(DriverEventKind::kIgnoredMessage), 1);

  // Idle again, and nothing but heartbeats after the last telemetry: no report, no failed.
  std::size_t idle_at = 0;
  ASSERT_TRUE(daemon.WaitFor(
      [](const Received& r) { return r.As<Heartbeat>() && r.As<Heartbeat>()->state == "idle"; },
      kWait, 0, &idle_at));
  for (const Received& r : daemon.Messages()) {
    EXPECT_FALSE(r.As<Report>() || r.As<Failed>()) << r.text;
  }

  // The arm is free again: the next dispatch runs.
  arm.hold_until_stop = false;
  daemon.Send(TestDispatch("exec-y"));
  const auto report = daemon.WaitForType<Report>(kWait);
  ASSERT_TRUE(report);
  EXPECT_EQ(report->As<Report>()->execution, "exec-y");
}

TEST(DriverClientTest, ARejectionEndsRunWithItsCode) {
  for (const char* code : {"duplicate_name", "protocol_version", "invalid_hello"}) {
    SCOPED_TRACE(code);
    FakeDaemonOptions options;
    options.reject = driver::Rejected{code, "a driver named arm-1 is connected"};
    FakeDaemon daemon(options);
    TestArm arm;
    RunningClient client(OptionsFor(daemon), arm);
    const auto result = client.Wait(kWait);
    ASSERT_TRUE(result) << "Run did not return";
    EXPECT_EQ(result->code, code);
    EXPECT_NE(result->message.find("a driver named arm-1 is connected"), std::string::npos)
        << result->message;
    EXPECT_EQ(daemon.Connections().size(), 1U);  // not retried
    EXPECT_TRUE(client.WaitForEvent(DriverEventKind::kRejected, 0ms));
  }
}

TEST(DriverClientTest, AWelcomeOfAnotherProtocolVersionEndsRun) {
  FakeDaemonOptions options;
  options.welcome_protocol = 2;
  FakeDaemon daemon(options);
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  const auto result = client.Wait(kWait);
  ASSERT_TRUE(result) << "Run did not return";
  EXPECT_EQ(result->code, kErrorProtocolVersion);
  EXPECT_NE(result->message.find("/protocol"), std::string::npos) << result->message;
  EXPECT_EQ(daemon.Connections().size(), 1U);
}

TEST(DriverClientTest, AWrongTokenEndsRunUnauthorized) {
  FakeDaemon daemon;
  TestArm arm;
  DriverOptions options = OptionsFor(daemon);
  options.token = "not-the-token";
  RunningClient client(options, arm);
  const auto result = client.Wait(kWait);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->code, kErrorUnauthorized);
  EXPECT_NE(result->message.find("401"), std::string::npos) << result->message;
  EXPECT_NE(result->message.find("no valid token"), std::string::npos) << result->message;
  EXPECT_EQ(daemon.Connections().size(), 1U);
  EXPECT_TRUE(daemon.Messages().empty());
}

TEST(DriverClientTest, ReconnectsWithABackOffThatGrowsAndStartsOverAfterAWelcome) {
  FakeDaemonOptions daemon_options;
  daemon_options.drop_on_hello = 3;  // connections 0, 1, 2 are cut at their hello
  FakeDaemon daemon(daemon_options);
  TestArm arm;
  DriverOptions options = OptionsFor(daemon);
  options.backoff.initial_s = 0.2;
  options.backoff.factor = 2.0;
  options.backoff.max_s = 0.6;
  options.backoff.jitter = 0.5;
  RunningClient client(options, arm);
  ExpectConnected(client);  // the 4th connection is welcomed

  // Cut after the welcome: the back-off starts over at initial_s.
  daemon.Drop();
  ExpectConnected(client, 2);

  const std::vector<ConnectionInfo> connections = daemon.Connections();
  ASSERT_EQ(connections.size(), 5U);
  // Ceilings 0.2, 0.4, 0.6 (capped), then 0.2 again; each delay in [(1 − jitter)·c, c], plus
  // the time to notice the cut and connect (loopback; slack for a loaded machine).
  const std::vector<double> ceilings = {0.2, 0.4, 0.6, 0.2};
  for (std::size_t k = 0; k < ceilings.size(); ++k) {
    ASSERT_TRUE(connections[k].closed) << "connection " << k;
    const double gap = SecondsBetween(*connections[k].closed, connections[k + 1].accepted);
    EXPECT_GE(gap, 0.5 * ceilings[k] - 0.005) << "gap after connection " << k;
    EXPECT_LE(gap, ceilings[k] + 0.25) << "gap after connection " << k;
  }
  // Every connection starts with the hello.
  for (int c = 0; c < 5; ++c) {
    const auto first = daemon.WaitFor([c](const Received& r) { return r.connection == c; }, kWait);
    ASSERT_TRUE(first);
    EXPECT_NE(first->As<Hello>(), nullptr) << "connection " << c << ": " << first->text;
  }
  const auto reconnecting = client.WaitForEvent(DriverEventKind::kReconnecting, 0ms, 4);
  ASSERT_TRUE(reconnecting);
  EXPECT_GT(reconnecting->delay_s, 0.0);
  EXPECT_LE(reconnecting->delay_s, 0.2);
}

TEST(DriverClientTest, ADropMidRunStopsTheArmAndTheDriverComesBack) {
  FakeDaemon daemon;
  TestArm arm;
  arm.hold_until_stop = true;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.Send(TestDispatch("exec-drop"));
  ASSERT_TRUE(daemon.WaitForType<Accepted>(kWait));
  daemon.Drop();
  ASSERT_TRUE(client.WaitForEvent(DriverEventKind::kExecutionStopped, kWait));
  EXPECT_TRUE(arm.saw_stop);
  ExpectConnected(client, 2);

  // The new connection says hello again, idle; nothing more about the dropped execution.
  const auto hello = daemon.WaitFor(
      [](const Received& r) { return r.connection == 1 && r.As<Hello>() != nullptr; }, kWait);
  ASSERT_TRUE(hello);
  const auto beat = daemon.WaitFor(
      [](const Received& r) { return r.connection == 1 && r.As<Heartbeat>() != nullptr; }, kWait);
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->As<Heartbeat>()->state, "idle");
  for (const Received& r : daemon.Messages()) {
    if (r.connection == 1) {
      EXPECT_TRUE(r.As<Hello>() || r.As<Heartbeat>()) << r.text;
    }
  }
}

TEST(DriverClientTest, IgnoresMalformedDaemonMessages) {
  FakeDaemon daemon;
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  daemon.SendText("this is not JSON");
  daemon.SendText(R"({"type": "no-such-message"})");
  daemon.SendText("[1, 2, 3]");
  daemon.SendText(R"({"type": "dispatch"})");                     // no execution id: ignored
  daemon.SendText(std::string("\x00\x01\xff binary", 10), true);  // a binary frame
  daemon.SendText(R"({"type": "welcome", "protocol": 1, "heartbeat_s": 1})");  // a second one
  // A dispatch with an execution id but no reference: refused "invalid", not left hanging.
  daemon.SendText(R"({"type": "dispatch", "execution": "exec-bad", "job": "j"})");
  const auto refused = daemon.WaitForType<Refused>(kWait);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->As<Refused>()->execution, "exec-bad");
  EXPECT_EQ(refused->As<Refused>()->code, "invalid");

  // Still connected and working.
  daemon.Send(TestDispatch("exec-ok"));
  EXPECT_TRUE(daemon.WaitForType<Report>(kWait));
  EXPECT_GE(client.CountEvents(DriverEventKind::kIgnoredMessage), 6);
  EXPECT_EQ(daemon.Connections().size(), 1U);
  EXPECT_FALSE(client.Wait(0ms));
  for (const Received& r : daemon.Messages()) EXPECT_TRUE(r.message) << r.text << ": " << r.error;
}

TEST(DriverClientTest, StopEndsRunPromptlyAndClosesTheConnection) {
  FakeDaemon daemon;
  TestArm arm;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);

  const auto start = Clock::now();
  client.client().Stop();
  const auto result = client.Wait(kWait);
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok()) << result->code << ": " << result->message;
  EXPECT_LT(SecondsBetween(start, Clock::now()), 1.0);
  ASSERT_TRUE(daemon.WaitForConnections(1, 0ms));
  // The daemon sees the close.
  for (int k = 0; k < 100 && !daemon.Connections()[0].closed; ++k)
    std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(daemon.Connections()[0].closed);
}

TEST(DriverClientTest, StopMidRunFailsTheExecutionAndStopsTheArm) {
  FakeDaemon daemon;
  TestArm arm;
  arm.hold_until_stop = true;
  RunningClient client(OptionsFor(daemon), arm);
  ExpectConnected(client);
  daemon.Send(TestDispatch("exec-s"));
  ASSERT_TRUE(daemon.WaitForType<Accepted>(kWait));

  const auto start = Clock::now();
  client.client().Stop();
  const auto result = client.Wait(kWait);
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok());
  EXPECT_LT(SecondsBetween(start, Clock::now()), 1.0);
  EXPECT_TRUE(arm.saw_stop);
  const auto failed = daemon.WaitForType<Failed>(kWait);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->As<Failed>()->execution, "exec-s");
  EXPECT_EQ(failed->As<Failed>()->reason, "the driver is stopping");
}

TEST(DriverClientTest, StopWhileWaitingToReconnectIsPrompt) {
  // A port nobody listens on: bound, then closed.
  unsigned short port = 0;
  {
    boost::asio::io_context ioc;
    boost::asio::ip::tcp::acceptor acceptor(ioc, {boost::asio::ip::address_v4::loopback(), 0});
    port = acceptor.local_endpoint().port();
  }
  TestArm arm;
  DriverOptions options;
  options.server = "http://127.0.0.1:" + std::to_string(port);
  options.token = "driver-secret";
  options.name = "arm-1";
  options.backoff.initial_s = 5.0;
  RunningClient client(options, arm);
  const auto reconnecting = client.WaitForEvent(DriverEventKind::kReconnecting, kWait);
  ASSERT_TRUE(reconnecting);
  EXPECT_GT(reconnecting->delay_s, 5.0 * 0.8 - 1e-9);
  const auto disconnected = client.WaitForEvent(DriverEventKind::kDisconnected, 0ms);
  ASSERT_TRUE(disconnected);
  EXPECT_NE(disconnected->message.find("cannot connect"), std::string::npos)
      << disconnected->message;

  const auto start = Clock::now();
  client.client().Stop();
  const auto result = client.Wait(kWait);
  ASSERT_TRUE(result);
  EXPECT_TRUE(result->ok());
  EXPECT_LT(SecondsBetween(start, Clock::now()), 0.5);
}

TEST(DriverClientTest, StopBeforeRunReturnsAtOnce) {
  TestArm arm;
  DriverOptions options;
  options.server = "http://127.0.0.1:9";
  options.token = "driver-secret";
  options.name = "arm-1";
  DriverClient client(options, arm);
  client.Stop();
  const RunResult result = client.Run();
  EXPECT_TRUE(result.ok()) << result.message;
}

TEST(DriverClientTest, InvalidOptionsOrDescriptionEndRunBeforeConnecting) {
  FakeDaemon daemon;
  {
    TestArm arm;
    DriverOptions options = OptionsFor(daemon);
    options.name = "arm 1";
    DriverClient client(options, arm);
    const RunResult result = client.Run();
    EXPECT_EQ(result.code, kErrorInvalidOptions);
    EXPECT_NE(result.message.find("name"), std::string::npos) << result.message;
  }
  {
    driver::Hello hello = TestHello();
    hello.springs.pop_back();  // 2 joints, 1 spring
    TestArm arm(hello);
    DriverClient client(OptionsFor(daemon), arm);
    const RunResult result = client.Run();
    EXPECT_EQ(result.code, kErrorInvalidHello);
    EXPECT_NE(result.message.find("/springs"), std::string::npos) << result.message;
  }
  EXPECT_TRUE(daemon.Connections().empty());
}

}  // namespace
}  // namespace springtune::drivers::testing
