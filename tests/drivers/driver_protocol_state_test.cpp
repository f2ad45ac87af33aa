// The driver SDK's protocol state machine (drivers/sdk/src/driver_protocol_state.hpp) driven
// with messages alone: no socket, no thread, no fake daemon. Each test feeds events (an upgrade,
// a daemon frame, a timer, the arm's answer, Stop) and checks the actions that come back —
// the frames, parsed with the protocol's own parser, the timers, the arm's `stop`, the events.
#include "driver_protocol_state.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "sdk_test_arm.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers::detail {
namespace {

namespace driver = proto::driver;
using drivers::testing::TestDispatch;
using drivers::testing::TestHello;
using std::chrono::milliseconds;
using Clock = ProtocolClock;

constexpr const char* kUrl = "ws://127.0.0.1:8080/v1/drivers/connect";
const Clock::time_point kT0 = Clock::time_point{} + std::chrono::hours(1);

std::string HelloText() {
  driver::Hello hello = TestHello();
  hello.name = "arm-1";
  return driver::Serialize(driver::DriverMessage(hello));
}

std::string Daemon(const driver::DaemonMessage& message) { return driver::Serialize(message); }

std::string WelcomeText(double heartbeat_s = 0.5) {
  driver::Welcome welcome;
  welcome.heartbeat_s = heartbeat_s;
  return Daemon(welcome);
}

template <typename T>
std::vector<T> All(const DriverActions& actions) {
  std::vector<T> found;
  for (const DriverAction& action : actions) {
    if (const auto* one = std::get_if<T>(&action)) found.push_back(*one);
  }
  return found;
}

template <typename T>
bool Has(const DriverActions& actions) {
  return !All<T>(actions).empty();
}

// The frames sent, read back as the daemon reads them.
std::vector<driver::DriverMessage> Sent(const DriverActions& actions) {
  std::vector<driver::DriverMessage> sent;
  for (const SendText& send : All<SendText>(actions)) {
    driver::Parsed<driver::DriverMessage> parsed = driver::ParseDriverMessage(send.text);
    EXPECT_TRUE(parsed.ok()) << send.text;
    if (parsed.ok()) sent.push_back(*parsed.message);
  }
  return sent;
}

// The one frame sent, as a T; fails the test when there is not exactly one or not a T.
template <typename T>
std::optional<T> SentOne(const DriverActions& actions) {
  const std::vector<driver::DriverMessage> sent = Sent(actions);
  EXPECT_EQ(sent.size(), 1U);
  if (sent.size() != 1) return std::nullopt;
  const T* one = std::get_if<T>(&sent.front());
  EXPECT_NE(one, nullptr) << driver::TypeOf(sent.front());
  if (one == nullptr) return std::nullopt;
  return *one;
}

std::vector<DriverEvent> Events(const DriverActions& actions) {
  std::vector<DriverEvent> events;
  for (const EmitEvent& emit : All<EmitEvent>(actions)) events.push_back(emit.event);
  return events;
}

// The one event of `kind`; fails the test when there is not exactly one.
std::optional<DriverEvent> EventOf(const DriverActions& actions, DriverEventKind kind) {
  std::vector<DriverEvent> found;
  for (const DriverEvent& event : Events(actions)) {
    if (event.kind == kind) found.push_back(event);
  }
  EXPECT_EQ(found.size(), 1U) << ToString(kind);
  if (found.size() != 1) return std::nullopt;
  return found.front();
}

std::optional<bool> ArmStop(const DriverActions& actions) {
  const std::vector<SetArmStop> stops = All<SetArmStop>(actions);
  if (stops.empty()) return std::nullopt;
  return stops.back().stop;
}

bool Contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

driver::Report TestReport(int cycles = 2) {
  driver::Report report;
  report.cycles = cycles;
  report.measured = {{"J1", 1.6}, {"J2", 2.4}, {"JT", nullptr}};
  report.i_rms = {0.5, 0.5};
  report.tracking_error = {0.01, 0.01};
  return report;
}

driver::Telemetry TestTelemetry() {
  driver::Telemetry batch;
  batch.t = {0.0, 0.001};
  batch.q = {{0.1, 0.1}, {0.1, 0.1}};
  batch.theta = batch.q;
  batch.current = batch.q;
  return batch;
}

class DriverProtocolStateTest : public ::testing::Test {
 protected:
  DriverProtocolState protocol{DriverProtocolSettings{kUrl, HelloText(), 10.0}};

  DriverActions Welcomed(double heartbeat_s = 0.5) {
    protocol.OnStart();
    protocol.OnUpgraded(kT0);
    return protocol.OnText(WelcomeText(heartbeat_s), kT0);
  }
  DriverActions DispatchOf(const std::string& execution) {
    return protocol.OnText(Daemon(TestDispatch(execution)), kT0);
  }
  // Welcomed, dispatched and accepted: the arm is running `execution`.
  void Running(const std::string& execution) {
    Welcomed();
    DispatchOf(execution);
    const DriverActions accepted =
        protocol.OnCheckDone(TestDispatch(execution), CheckOutcome::Accept());
    ASSERT_TRUE(Has<RunArm>(accepted));
  }
  std::optional<driver::Heartbeat> Beat(Clock::time_point at) {
    return SentOne<driver::Heartbeat>(protocol.OnHeartbeatTimer(at));
  }
};

// ---- connecting ----

TEST_F(DriverProtocolStateTest, StartNamesTheUrlAndSendsNothing) {
  const DriverActions actions = protocol.OnStart();
  const auto event = EventOf(actions, DriverEventKind::kConnecting);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, std::string("connecting to ") + kUrl);
  EXPECT_FALSE(Has<SendText>(actions));
}

TEST_F(DriverProtocolStateTest, HelloIsTheFirstFrameAndTheWelcomeTimerStarts) {
  protocol.OnStart();
  const DriverActions actions = protocol.OnUpgraded(kT0);
  const auto hello = SentOne<driver::Hello>(actions);
  ASSERT_TRUE(hello);
  EXPECT_EQ(hello->name, "arm-1");
  const std::vector<StartTimer> timers = All<StartTimer>(actions);
  ASSERT_EQ(timers.size(), 1U);
  EXPECT_EQ(timers[0].timer, ProtocolTimer::kWelcome);
  EXPECT_EQ(timers[0].at, kT0 + std::chrono::seconds(10));
  // Once only: a second upgrade event is not a second hello.
  EXPECT_TRUE(protocol.OnUpgraded(kT0).empty());
}

TEST_F(DriverProtocolStateTest, NothingIsAnsweredBeforeTheUpgrade) {
  EXPECT_TRUE(protocol.OnText(WelcomeText(), kT0).empty());
  EXPECT_TRUE(protocol.OnBinary(10).empty());
  EXPECT_TRUE(protocol.OnHeartbeatTimer(kT0).empty());
  EXPECT_TRUE(protocol.OnWelcomeTimer().empty());
  EXPECT_FALSE(protocol.end().welcomed);
}

TEST_F(DriverProtocolStateTest, UpgradeDeclined401IsFatalUnauthorized) {
  const DriverActions actions =
      protocol.OnUpgradeDeclined(401, R"({"error": {"code": "unauthorized", "message": "no"}})");
  ASSERT_TRUE(protocol.end().fatal);
  EXPECT_EQ(protocol.end().fatal->code, kErrorUnauthorized);
  EXPECT_TRUE(Contains(protocol.end().fatal->message, "HTTP 401 (no): the token is not accepted"))
      << protocol.end().fatal->message;
  const auto rejected = EventOf(actions, DriverEventKind::kRejected);
  ASSERT_TRUE(rejected);
  EXPECT_EQ(rejected->code, kErrorUnauthorized);
  ASSERT_EQ(All<DropConnection>(actions).size(), 1U);
  EXPECT_EQ(ArmStop(actions), true);
}

TEST_F(DriverProtocolStateTest, UpgradeDeclined403IsFatalForbidden) {
  protocol.OnUpgradeDeclined(403, "");
  ASSERT_TRUE(protocol.end().fatal);
  EXPECT_EQ(protocol.end().fatal->code, kErrorForbidden);
  EXPECT_TRUE(Contains(protocol.end().fatal->message, "not of role driver"));
}

TEST_F(DriverProtocolStateTest, OtherDeclinedUpgradeIsRetried) {
  const DriverActions actions = protocol.OnUpgradeDeclined(503, "not json");
  EXPECT_FALSE(protocol.end().fatal);
  EXPECT_FALSE(Has<EmitEvent>(actions));
  const std::vector<DropConnection> drops = All<DropConnection>(actions);
  ASSERT_EQ(drops.size(), 1U);
  EXPECT_EQ(drops[0].why, "the daemon declined the WebSocket upgrade: HTTP 503");
  EXPECT_EQ(protocol.end().why, drops[0].why);
}

// ---- welcome, rejection ----

TEST_F(DriverProtocolStateTest, WelcomeConnectsAndStartsTheHeartbeats) {
  const DriverActions actions = Welcomed(0.5);
  EXPECT_TRUE(protocol.end().welcomed);
  const std::vector<CancelTimer> cancels = All<CancelTimer>(actions);
  ASSERT_EQ(cancels.size(), 1U);
  EXPECT_EQ(cancels[0].timer, ProtocolTimer::kWelcome);
  const std::vector<StartTimer> timers = All<StartTimer>(actions);
  ASSERT_EQ(timers.size(), 1U);
  EXPECT_EQ(timers[0].timer, ProtocolTimer::kHeartbeat);
  EXPECT_EQ(timers[0].at, kT0 + milliseconds(500));
  const auto connected = EventOf(actions, DriverEventKind::kConnected);
  ASSERT_TRUE(connected);
  EXPECT_EQ(connected->message, std::string("connected to ") + kUrl + " (heartbeat every 0.5 s)");
  EXPECT_FALSE(Has<SendText>(actions));
}

TEST_F(DriverProtocolStateTest, HeartbeatsKeepAFixedRateAndStartOverAfterAStall) {
  Welcomed(0.5);
  // On time, or late by less than an interval: the next is due one interval after the last due.
  DriverActions actions = protocol.OnHeartbeatTimer(kT0 + milliseconds(520));
  const auto beat = SentOne<driver::Heartbeat>(actions);
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->state, "idle");
  EXPECT_EQ(beat->execution, "");
  ASSERT_EQ(All<StartTimer>(actions).size(), 1U);
  EXPECT_EQ(All<StartTimer>(actions)[0].at, kT0 + milliseconds(1000));
  // A stall of several intervals: no burst, the next is an interval from now.
  actions = protocol.OnHeartbeatTimer(kT0 + milliseconds(3200));
  EXPECT_EQ(Sent(actions).size(), 1U);
  ASSERT_EQ(All<StartTimer>(actions).size(), 1U);
  EXPECT_EQ(All<StartTimer>(actions)[0].at, kT0 + milliseconds(3700));
}

TEST_F(DriverProtocolStateTest, WelcomeTimeoutClosesGracefullyAndIsRetried) {
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  const DriverActions actions = protocol.OnWelcomeTimer();
  const std::vector<CloseConnection> closes = All<CloseConnection>(actions);
  ASSERT_EQ(closes.size(), 1U);
  EXPECT_EQ(closes[0].why, "no welcome from the daemon within 10 s of the hello");
  EXPECT_EQ(ArmStop(actions), true);
  EXPECT_EQ(All<CancelTimer>(actions).size(), 2U);
  EXPECT_FALSE(protocol.end().fatal);
  EXPECT_FALSE(protocol.end().welcomed);
  // The connection then ends with that reason, whatever the transport says.
  const DriverActions lost = protocol.OnConnectionLost("closed");
  ASSERT_EQ(All<DropConnection>(lost).size(), 1U);
  EXPECT_EQ(protocol.end().why, closes[0].why);
}

TEST_F(DriverProtocolStateTest, WelcomeTimerAfterTheWelcomeDoesNothing) {
  Welcomed();
  EXPECT_TRUE(protocol.OnWelcomeTimer().empty());
}

TEST_F(DriverProtocolStateTest, RejectionIsFatalWithItsCodeAndCloses) {
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  const DriverActions actions = protocol.OnText(
      Daemon(driver::Rejected{"duplicate_name", "a driver named \"arm-1\" is connected"}), kT0);
  ASSERT_TRUE(protocol.end().fatal);
  EXPECT_EQ(protocol.end().fatal->code, kErrorDuplicateName);
  EXPECT_EQ(protocol.end().fatal->message,
            std::string("the daemon at ") + kUrl +
                " rejected the driver (duplicate_name): a driver named \"arm-1\" is connected");
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kRejected));
  const std::vector<CloseConnection> closes = All<CloseConnection>(actions);
  ASSERT_EQ(closes.size(), 1U);
  EXPECT_EQ(closes[0].why, "rejected (duplicate_name)");
  EXPECT_FALSE(Has<SendText>(actions));
}

TEST_F(DriverProtocolStateTest, WelcomeOfAnotherVersionIsFatal) {
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  const DriverActions actions =
      protocol.OnText(R"({"type": "welcome", "protocol": 2, "heartbeat_s": 1})", kT0);
  ASSERT_TRUE(protocol.end().fatal);
  EXPECT_EQ(protocol.end().fatal->code, kErrorProtocolVersion);
  EXPECT_TRUE(Contains(protocol.end().fatal->message, "speaks another protocol"));
  ASSERT_EQ(All<CloseConnection>(actions).size(), 1U);
  EXPECT_EQ(All<CloseConnection>(actions)[0].why, "protocol version mismatch");
}

TEST_F(DriverProtocolStateTest, WelcomeOrRejectionAfterTheWelcomeIsIgnored) {
  Welcomed();
  DriverActions actions = protocol.OnText(WelcomeText(), kT0);
  auto ignored = EventOf(actions, DriverEventKind::kIgnoredMessage);
  ASSERT_TRUE(ignored);
  EXPECT_EQ(ignored->message, "ignored a welcome after the welcome");
  actions = protocol.OnText(Daemon(driver::Rejected{"invalid_hello", "late"}), kT0);
  ignored = EventOf(actions, DriverEventKind::kIgnoredMessage);
  ASSERT_TRUE(ignored);
  EXPECT_EQ(ignored->message, "ignored a rejection after the welcome");
  EXPECT_FALSE(protocol.end().fatal);
  EXPECT_FALSE(Has<CloseConnection>(actions));
}

TEST_F(DriverProtocolStateTest, DispatchOrAbortBeforeTheWelcomeIsIgnored) {
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  DriverActions actions = DispatchOf("exec-1");
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kIgnoredMessage));
  EXPECT_EQ(Events(actions)[0].message, "ignored a dispatch before the welcome");
  EXPECT_FALSE(Has<StartExecution>(actions));
  EXPECT_FALSE(Has<SendText>(actions));
  actions = protocol.OnText(Daemon(driver::Abort{"exec-1", "user"}), kT0);
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kIgnoredMessage));
  EXPECT_EQ(Events(actions)[0].message, "ignored an abort before the welcome");
  EXPECT_FALSE(ArmStop(actions));
}

// ---- daemon messages that do not parse ----

TEST_F(DriverProtocolStateTest, UnreadableMessageIsIgnoredAndQuotedShort) {
  Welcomed();
  const std::string long_text = "{\"type\": \"welcome\", \"x\": \"" + std::string(300, 'a') + "\"}";
  const DriverActions actions = protocol.OnText(long_text, kT0);
  const auto ignored = EventOf(actions, DriverEventKind::kIgnoredMessage);
  ASSERT_TRUE(ignored);
  EXPECT_TRUE(Contains(ignored->message, "ignored a daemon message that does not parse ("));
  EXPECT_TRUE(Contains(ignored->message, "...\" (" + std::to_string(long_text.size()) + " bytes)"))
      << ignored->message;
  EXPECT_FALSE(Has<SendText>(actions));
  EXPECT_FALSE(Has<CloseConnection>(actions));
}

TEST_F(DriverProtocolStateTest, UnreadableDispatchWithAnExecutionIsRefusedInvalid) {
  Welcomed();
  const DriverActions actions =
      protocol.OnText(R"({"type": "dispatch", "execution": "exec-bad", "cycles": 0})", kT0);
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->execution, "exec-bad");
  EXPECT_EQ(refused->code, kRefusedInvalid);
  EXPECT_TRUE(Contains(refused->reason, "the dispatch does not pass the protocol's checks: "));
  const auto event = EventOf(actions, DriverEventKind::kDispatchRefused);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->execution, "exec-bad");
  EXPECT_FALSE(Has<StartExecution>(actions));
  // Not in hand: the next dispatch runs.
  EXPECT_TRUE(Has<StartExecution>(DispatchOf("exec-2")));
}

TEST_F(DriverProtocolStateTest, UnreadableDispatchWithoutAnExecutionIsIgnored) {
  Welcomed();
  const DriverActions actions = protocol.OnText(R"({"type": "dispatch", "execution": 7})", kT0);
  EXPECT_FALSE(Has<SendText>(actions));
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kIgnoredMessage));
}

TEST_F(DriverProtocolStateTest, UnreadableDispatchBeforeTheWelcomeIsIgnored) {
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  const DriverActions actions =
      protocol.OnText(R"({"type": "dispatch", "execution": "exec-bad", "cycles": 0})", kT0);
  EXPECT_FALSE(Has<SendText>(actions));
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kIgnoredMessage));
}

TEST_F(DriverProtocolStateTest, BinaryFrameIsIgnored) {
  Welcomed();
  const DriverActions actions = protocol.OnBinary(12);
  const auto ignored = EventOf(actions, DriverEventKind::kIgnoredMessage);
  ASSERT_TRUE(ignored);
  EXPECT_EQ(ignored->message, "ignored a binary frame of 12 bytes (the protocol is JSON text)");
  EXPECT_EQ(actions.size(), 1U);
}

// ---- dispatches ----

TEST_F(DriverProtocolStateTest, DispatchStartsAnExecutionWithTheStopLowered) {
  Welcomed();
  const DriverActions actions = DispatchOf("exec-1");
  EXPECT_EQ(ArmStop(actions), false);
  const std::vector<StartExecution> starts = All<StartExecution>(actions);
  ASSERT_EQ(starts.size(), 1U);
  EXPECT_EQ(starts[0].dispatch.execution, "exec-1");
  EXPECT_FALSE(Has<SendText>(actions));  // the arm answers, not the protocol
}

TEST_F(DriverProtocolStateTest, SecondDispatchIsRefusedBusyWithoutTheArm) {
  Welcomed();
  DispatchOf("exec-a");
  const DriverActions actions = DispatchOf("exec-b");
  EXPECT_FALSE(Has<StartExecution>(actions));
  EXPECT_FALSE(ArmStop(actions));
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->execution, "exec-b");
  EXPECT_EQ(refused->code, kRefusedBusy);
  EXPECT_EQ(refused->reason, "the arm is running execution exec-a");
  const auto event = EventOf(actions, DriverEventKind::kDispatchRefused);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, "dispatch exec-b refused (busy with exec-a)");
}

TEST_F(DriverProtocolStateTest, ArmRefusalIsSentAndFreesTheArm) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions = protocol.OnCheckDone(
      TestDispatch("exec-1"), CheckOutcome::Refuse(kRefusedSprings, "joint 1: K 20 vs 10"));
  EXPECT_FALSE(Has<RunArm>(actions));
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, kRefusedSprings);
  EXPECT_EQ(refused->reason, "joint 1: K 20 vs 10");
  const auto event = EventOf(actions, DriverEventKind::kDispatchRefused);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, "dispatch exec-1 refused (springs): joint 1: K 20 vs 10");
  EXPECT_TRUE(Has<StartExecution>(DispatchOf("exec-2")));
}

TEST_F(DriverProtocolStateTest, ArmRefusalCodeOutsideTheProtocolIsSentAsInvalid) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions = protocol.OnCheckDone(
      TestDispatch("exec-1"), CheckOutcome::Refuse("not_homed", "home the arm first"));
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, kRefusedInvalid);
  EXPECT_EQ(refused->reason, "not_homed: home the arm first");
}

TEST_F(DriverProtocolStateTest, LongRefusalReasonIsClippedToWhatTheProtocolTakes) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions = protocol.OnCheckDone(
      TestDispatch("exec-1"), CheckOutcome::Refuse(kRefusedLimits, std::string(5000, 'x')));
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->reason.size(), static_cast<std::size_t>(driver::kMaxTextLength));
}

TEST_F(DriverProtocolStateTest, AcceptanceFillsZeroMismatchAndRunsTheArm) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions =
      protocol.OnCheckDone(TestDispatch("exec-1"), CheckOutcome::Accept());
  EXPECT_TRUE(Has<RunArm>(actions));
  const auto accepted = SentOne<driver::Accepted>(actions);
  ASSERT_TRUE(accepted);
  EXPECT_EQ(accepted->execution, "exec-1");
  EXPECT_EQ(accepted->stiffness_mismatch, (std::vector<double>{0.0, 0.0}));
  const auto event = EventOf(actions, DriverEventKind::kDispatchAccepted);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, "dispatch exec-1 accepted (job job-1, 2 cycles)");
}

TEST_F(DriverProtocolStateTest, InvalidAcceptanceBecomesARefusal) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions = protocol.OnCheckDone(
      TestDispatch("exec-1"), CheckOutcome::Accept({std::numeric_limits<double>::quiet_NaN(), 0}));
  EXPECT_FALSE(Has<RunArm>(actions));
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, kRefusedInvalid);
  EXPECT_TRUE(Contains(refused->reason, "the arm accepted with an invalid answer: "));
  EXPECT_TRUE(Has<StartExecution>(DispatchOf("exec-2")));
}

TEST_F(DriverProtocolStateTest, ExecutionThatCannotStartIsRefusedAndFreesTheArm) {
  Welcomed();
  DispatchOf("exec-1");
  const DriverActions actions =
      protocol.OnExecutionNotStarted("exec-1", "Resource temporarily unavailable");
  const auto refused = SentOne<driver::Refused>(actions);
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->code, kRefusedInvalid);
  EXPECT_EQ(refused->reason,
            "the driver cannot start an execution: Resource temporarily unavailable");
  EXPECT_TRUE(Has<StartExecution>(DispatchOf("exec-2")));
}

// ---- the run ----

TEST_F(DriverProtocolStateTest, HeartbeatSaysRunningFromTheAcceptanceToTheReport) {
  Welcomed(0.5);
  DispatchOf("exec-1");
  auto beat = Beat(kT0 + milliseconds(500));
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->state, "idle");  // checking is not running yet
  protocol.OnCheckDone(TestDispatch("exec-1"), CheckOutcome::Accept());
  beat = Beat(kT0 + milliseconds(1000));
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->state, "running");
  EXPECT_EQ(beat->execution, "exec-1");
  protocol.OnRunDone("exec-1", ExecutionReport::Completed(TestReport()));
  beat = Beat(kT0 + milliseconds(1500));
  ASSERT_TRUE(beat);
  EXPECT_EQ(beat->state, "idle");
  EXPECT_EQ(beat->execution, "");
}

TEST_F(DriverProtocolStateTest, ReportIsSentWithTheExecutionAndUnmeasuredIndices) {
  Running("exec-1");
  driver::Report report = TestReport(2);
  report.measured = nullptr;
  const DriverActions actions = protocol.OnRunDone("exec-1", ExecutionReport::Completed(report));
  const auto sent = SentOne<driver::Report>(actions);
  ASSERT_TRUE(sent);
  EXPECT_EQ(sent->execution, "exec-1");
  EXPECT_EQ(sent->measured, (nlohmann::json{{"J1", nullptr}, {"J2", nullptr}, {"JT", nullptr}}));
  const auto event = EventOf(actions, DriverEventKind::kExecutionFinished);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, "execution exec-1 finished: 2 cycles, report sent");
  EXPECT_TRUE(Has<StartExecution>(DispatchOf("exec-2")));
}

TEST_F(DriverProtocolStateTest, InvalidReportBecomesFailed) {
  Running("exec-1");
  driver::Report report = TestReport();
  report.i_rms = {0.5, std::numeric_limits<double>::infinity()};
  const DriverActions actions = protocol.OnRunDone("exec-1", ExecutionReport::Completed(report));
  const auto failed = SentOne<driver::Failed>(actions);
  ASSERT_TRUE(failed);
  EXPECT_TRUE(Contains(failed->reason, "the arm's report is invalid: ")) << failed->reason;
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kExecutionFailed));
}

TEST_F(DriverProtocolStateTest, FailedRunSendsFailedWithTheArmsReason) {
  Running("exec-1");
  DriverActions actions = protocol.OnRunDone("exec-1", ExecutionReport::Failed("motor 2 fault"));
  auto failed = SentOne<driver::Failed>(actions);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->reason, "motor 2 fault");
  const auto event = EventOf(actions, DriverEventKind::kExecutionFailed);
  ASSERT_TRUE(event);
  EXPECT_EQ(event->message, "execution exec-1 failed: motor 2 fault");

  DispatchOf("exec-2");
  protocol.OnCheckDone(TestDispatch("exec-2"), CheckOutcome::Accept());
  actions = protocol.OnRunDone("exec-2", ExecutionReport::Failed(""));
  failed = SentOne<driver::Failed>(actions);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->reason, "the arm gave no reason");
}

TEST_F(DriverProtocolStateTest, TelemetryGoesOutNamedAndBoundedAsTelemetry) {
  Running("exec-1");
  const DriverActions actions = protocol.OnTelemetry("exec-1", TestTelemetry());
  const std::vector<SendText> sends = All<SendText>(actions);
  ASSERT_EQ(sends.size(), 1U);
  EXPECT_TRUE(sends[0].telemetry);
  const auto batch = SentOne<driver::Telemetry>(actions);
  ASSERT_TRUE(batch);
  EXPECT_EQ(batch->execution, "exec-1");
  EXPECT_EQ(batch->t.size(), 2U);
}

TEST_F(DriverProtocolStateTest, InvalidTelemetryIsWarnedOnceAndCountedAtTheEnd) {
  Running("exec-1");
  driver::Telemetry bad = TestTelemetry();
  bad.q[1] = {0.1};  // rows of different lengths
  DriverActions actions = protocol.OnTelemetry("exec-1", bad);
  EXPECT_FALSE(Has<SendText>(actions));
  const auto warning = EventOf(actions, DriverEventKind::kWarning);
  ASSERT_TRUE(warning);
  EXPECT_TRUE(Contains(warning->message, "a telemetry batch of execution exec-1 fails"));
  actions = protocol.OnTelemetry("exec-1", bad);
  EXPECT_TRUE(actions.empty());
  actions = protocol.OnTelemetry("exec-1", bad);
  EXPECT_TRUE(actions.empty());
  actions = protocol.OnRunDone("exec-1", ExecutionReport::Completed(TestReport()));
  const auto summary = EventOf(actions, DriverEventKind::kWarning);
  ASSERT_TRUE(summary);
  EXPECT_EQ(summary->message,
            "3 telemetry batches of execution exec-1 failed the protocol's checks and were not "
            "sent");
  // The count belongs to the execution: the next one starts from none.
  DispatchOf("exec-2");
  protocol.OnCheckDone(TestDispatch("exec-2"), CheckOutcome::Accept());
  EXPECT_TRUE(EventOf(protocol.OnTelemetry("exec-2", bad), DriverEventKind::kWarning));
  actions = protocol.OnRunDone("exec-2", ExecutionReport::Completed(TestReport()));
  ASSERT_EQ(Events(actions).size(), 1U);  // one bad batch: its warning was enough
  EXPECT_EQ(Events(actions)[0].kind, DriverEventKind::kExecutionFinished);
}

// ---- abort ----

TEST_F(DriverProtocolStateTest, AbortOfTheRunningExecutionStopsTheArmAndNothingMoreIsSent) {
  Running("exec-1");
  DriverActions actions = protocol.OnText(Daemon(driver::Abort{"exec-1", "the user asked"}), kT0);
  EXPECT_EQ(ArmStop(actions), true);
  EXPECT_FALSE(Has<SendText>(actions));
  actions = protocol.OnRunDone("exec-1", ExecutionReport::Failed("stopped"));
  EXPECT_FALSE(Has<SendText>(actions));
  const auto stopped = EventOf(actions, DriverEventKind::kExecutionStopped);
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->message,
            "execution exec-1 stopped mid-run: aborted by the daemon (the user asked)");
  // The connection goes on; the next dispatch lowers the stop again.
  EXPECT_EQ(ArmStop(DispatchOf("exec-2")), false);
}

TEST_F(DriverProtocolStateTest, AbortWhileCheckingEndsTheDispatchBeforeItStarts) {
  Welcomed();
  DispatchOf("exec-1");
  protocol.OnText(Daemon(driver::Abort{"exec-1", "changed my mind"}), kT0);
  const DriverActions actions =
      protocol.OnCheckDone(TestDispatch("exec-1"), CheckOutcome::Accept());
  EXPECT_FALSE(Has<RunArm>(actions));
  EXPECT_FALSE(Has<SendText>(actions));
  const auto stopped = EventOf(actions, DriverEventKind::kExecutionStopped);
  ASSERT_TRUE(stopped);
  EXPECT_TRUE(Contains(stopped->message, "stopped before it started: aborted by the daemon"));
}

TEST_F(DriverProtocolStateTest, AbortOfAnotherExecutionIsIgnored) {
  Running("exec-1");
  const DriverActions actions = protocol.OnText(Daemon(driver::Abort{"exec-9", "x"}), kT0);
  EXPECT_FALSE(ArmStop(actions));
  const auto ignored = EventOf(actions, DriverEventKind::kIgnoredMessage);
  ASSERT_TRUE(ignored);
  EXPECT_EQ(ignored->message, "ignored an abort of execution exec-9, not running here");
}

// ---- Stop() ----

TEST_F(DriverProtocolStateTest, StopMidRunSendsFailedOnceAndCloses) {
  Running("exec-1");
  DriverActions actions = protocol.OnStop();
  EXPECT_EQ(ArmStop(actions), true);
  const auto failed = SentOne<driver::Failed>(actions);
  ASSERT_TRUE(failed);
  EXPECT_EQ(failed->execution, "exec-1");
  EXPECT_EQ(failed->reason, "the driver is stopping");
  ASSERT_TRUE(EventOf(actions, DriverEventKind::kExecutionFailed));
  ASSERT_EQ(All<CloseConnection>(actions).size(), 1U);
  EXPECT_EQ(All<CloseConnection>(actions)[0].why, "stopped");
  // What the arm returns now, and its last telemetry, are not news.
  EXPECT_TRUE(protocol.OnTelemetry("exec-1", TestTelemetry()).empty());
  actions = protocol.OnRunDone("exec-1", ExecutionReport::Completed(TestReport()));
  EXPECT_FALSE(Has<SendText>(actions));
  EXPECT_TRUE(Events(actions).empty());
  EXPECT_FALSE(protocol.end().fatal);
}

TEST_F(DriverProtocolStateTest, StopWhileCheckingSendsNothingForTheDispatch) {
  Welcomed();
  DispatchOf("exec-1");
  DriverActions actions = protocol.OnStop();
  EXPECT_FALSE(Has<SendText>(actions));  // nothing accepted yet: the close says it all
  ASSERT_TRUE(Has<CloseConnection>(actions));
  actions = protocol.OnCheckDone(TestDispatch("exec-1"), CheckOutcome::Accept());
  EXPECT_FALSE(Has<RunArm>(actions));
  EXPECT_FALSE(Has<SendText>(actions));
}

TEST_F(DriverProtocolStateTest, SecondStopWhileClosingSaysNothingNew) {
  Running("exec-1");
  ASSERT_TRUE(SentOne<driver::Failed>(protocol.OnStop()));
  const DriverActions actions = protocol.OnStop();
  EXPECT_FALSE(Has<SendText>(actions));
  EXPECT_FALSE(Has<CloseConnection>(actions));
  EXPECT_TRUE(Events(actions).empty());
}

TEST_F(DriverProtocolStateTest, StopAfterARejectionHasNothingToSend) {
  // Closing after a rejection: no execution runs, so Stop() has nothing to send.
  protocol.OnStart();
  protocol.OnUpgraded(kT0);
  protocol.OnText(Daemon(driver::Rejected{"invalid_hello", "bad"}), kT0);
  const DriverActions actions = protocol.OnStop();
  EXPECT_FALSE(Has<SendText>(actions));
  EXPECT_FALSE(Has<CloseConnection>(actions));
  ASSERT_TRUE(protocol.end().fatal);
  EXPECT_EQ(protocol.end().why, "rejected (invalid_hello)");
}

TEST_F(DriverProtocolStateTest, StopWhileConnectingDropsAtOnce) {
  protocol.OnStart();
  const DriverActions actions = protocol.OnStop();
  EXPECT_EQ(ArmStop(actions), true);
  ASSERT_EQ(All<DropConnection>(actions).size(), 1U);
  EXPECT_EQ(protocol.end().why, "stopped");
  // An upgrade that completes meanwhile sends no hello.
  EXPECT_TRUE(protocol.OnUpgraded(kT0).empty());
  EXPECT_TRUE(protocol.OnStop().empty());
}

// ---- the connection's end ----

TEST_F(DriverProtocolStateTest, LostConnectionStopsTheArmOnceAndKeepsTheFirstReason) {
  Welcomed();
  DriverActions actions = protocol.OnConnectionLost("the connection broke: reset");
  EXPECT_EQ(ArmStop(actions), true);
  ASSERT_EQ(All<DropConnection>(actions).size(), 1U);
  EXPECT_EQ(protocol.end().why, "the connection broke: reset");
  EXPECT_TRUE(protocol.end().welcomed);
  EXPECT_TRUE(protocol.OnConnectionLost("again").empty());
  EXPECT_EQ(protocol.end().why, "the connection broke: reset");
  EXPECT_TRUE(protocol.OnText(WelcomeText(), kT0).empty());
  EXPECT_TRUE(protocol.OnHeartbeatTimer(kT0).empty());
}

TEST_F(DriverProtocolStateTest, RunEndingAfterTheConnectionIsGoneSendsNothing) {
  Running("exec-1");
  protocol.OnConnectionLost("the daemon closed the connection");
  EXPECT_TRUE(protocol.OnTelemetry("exec-1", TestTelemetry()).empty());
  const DriverActions actions =
      protocol.OnRunDone("exec-1", ExecutionReport::Completed(TestReport()));
  EXPECT_FALSE(Has<SendText>(actions));
  const auto stopped = EventOf(actions, DriverEventKind::kExecutionStopped);
  ASSERT_TRUE(stopped);
  EXPECT_EQ(stopped->message, "execution exec-1 stopped mid-run: the connection is gone");
}

TEST_F(DriverProtocolStateTest, FramesWhileClosingAreNotAnswered) {
  Welcomed();
  protocol.OnStop();
  EXPECT_TRUE(DispatchOf("exec-1").empty());
  EXPECT_TRUE(protocol.OnBinary(3).empty());
  EXPECT_TRUE(protocol.OnText("not json", kT0).empty());
  EXPECT_TRUE(protocol.OnHeartbeatTimer(kT0 + std::chrono::seconds(1)).empty());
}

}  // namespace
}  // namespace springtune::drivers::detail
