// The generic dispatch checks (dispatch_check.hpp) and the Arm's default CheckDispatch that
// composes them, without a connection: codes, the figures in the reasons, the tolerances.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "sdk_test_arm.hpp"
#include "springtune/drivers/dispatch_check.hpp"

namespace springtune::drivers::testing {
namespace {

bool Mentions(const CheckOutcome& outcome, const std::string& text) {
  return outcome.reason.find(text) != std::string::npos;
}

TEST(DispatchCheckTest, AcceptsAMatchingDispatchAndReportsTheMismatch) {
  const CheckOutcome springs = CheckSprings(TestHello(), TestDispatch("e", 2, 10.5));
  ASSERT_TRUE(springs.accepted) << springs.reason;
  ASSERT_EQ(springs.stiffness_mismatch.size(), 2U);
  EXPECT_NEAR(springs.stiffness_mismatch[1], 0.5 / 10.5, 1e-12);
  EXPECT_TRUE(CheckJoints(TestHello(), TestDispatch("e")).accepted);
  EXPECT_TRUE(CheckLimits(TestHello(), TestDispatch("e")).accepted);
}

TEST(DispatchCheckTest, RefusesAnotherJointCount) {
  const CheckOutcome outcome = CheckJoints(TestHello(), TestDispatch("e", 3));
  EXPECT_FALSE(outcome.accepted);
  EXPECT_EQ(outcome.code, kRefusedJointCount);
  EXPECT_TRUE(Mentions(outcome, "3 joints")) << outcome.reason;
  EXPECT_TRUE(Mentions(outcome, "the arm has 2")) << outcome.reason;
}

TEST(DispatchCheckTest, RefusesAnotherActuatorAsASpringsQuestion) {
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.actuator = "pea";
  const CheckOutcome outcome = CheckJoints(TestHello(), dispatch);
  EXPECT_EQ(outcome.code, kRefusedSprings);
  EXPECT_TRUE(Mentions(outcome, "\"pea\"")) << outcome.reason;
}

TEST(DispatchCheckTest, RefusesAPositionBeyondTheLimitNamingJointAndTime) {
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.q[1][4] = 3.2;  // limit 3 rad; the 5th sample of 16 per second, of the 2nd joint
  const CheckOutcome outcome = CheckLimits(TestHello(), dispatch);
  EXPECT_EQ(outcome.code, kRefusedLimits);
  // For people, joints and samples count from 1 (issue 15).
  EXPECT_TRUE(Mentions(outcome, "joint 2's position")) << outcome.reason;
  EXPECT_TRUE(Mentions(outcome, "sample 5 (t = 0.25 s)")) << outcome.reason;
  EXPECT_TRUE(Mentions(outcome, "above its limit 3")) << outcome.reason;
}

TEST(DispatchCheckTest, RefusesTorqueAndSpeedBeyondTheLimits) {
  driver::Dispatch torque = TestDispatch("e");
  torque.tau[0][2] = -25.0;  // limit 20 N·m
  const CheckOutcome t = CheckLimits(TestHello(), torque);
  EXPECT_EQ(t.code, kRefusedLimits);
  EXPECT_TRUE(Mentions(t, "torque")) << t.reason;
  EXPECT_TRUE(Mentions(t, "below its limit -20")) << t.reason;

  // A jump of 4 rad in one sample at 16 Hz: 64 rad/s against 50.
  driver::Dispatch speed = TestDispatch("e");
  speed.theta[0][7] = speed.theta[0][6] + 4.0;
  const CheckOutcome s = CheckLimits(TestHello(), speed);
  EXPECT_EQ(s.code, kRefusedLimits);
  EXPECT_TRUE(Mentions(s, "motor speed")) << s.reason;
}

TEST(DispatchCheckTest, TheSpeedCheckWrapsAroundThePeriod) {
  // The step from the last sample back to the first is part of the repeated reference.
  // A ramp up to 3.5 rad: 3.7 rad/s inside the period, −56 rad/s from the last sample back.
  driver::Dispatch dispatch = TestDispatch("e");
  for (std::size_t i = 0; i < 16; ++i) dispatch.theta[0][i] = 3.5 * static_cast<double>(i) / 15;
  const CheckOutcome outcome = CheckLimits(TestHello(), dispatch);
  EXPECT_EQ(outcome.code, kRefusedLimits);
  EXPECT_TRUE(Mentions(outcome, "sample 16")) << outcome.reason;
}

TEST(DispatchCheckTest, AReferenceExactlyAtABoundPasses) {
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.q[0][0] = 3.0;
  dispatch.tau[1][3] = -20.0;
  EXPECT_TRUE(CheckLimits(TestHello(), dispatch).accepted);
}

TEST(DispatchCheckTest, NoLimitsNoLimitChecks) {
  driver::Hello hello = TestHello();
  hello.limits.clear();
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.q[0][0] = 100.0;
  EXPECT_TRUE(CheckLimits(hello, dispatch).accepted);
}

TEST(DispatchCheckTest, RefusesSpringsOutOfToleranceWithTheFigures) {
  const CheckOutcome outcome = CheckSprings(TestHello(), TestDispatch("e", 2, 12.0));
  EXPECT_EQ(outcome.code, kRefusedSprings);
  EXPECT_TRUE(Mentions(outcome, "joint 1 has K = 10")) << outcome.reason;
  EXPECT_TRUE(Mentions(outcome, "wants K = 12")) << outcome.reason;
  EXPECT_TRUE(Mentions(outcome, "16.7 % > tolerance 10 %")) << outcome.reason;
}

TEST(DispatchCheckTest, RigidMatchesOnlyRigid) {
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.springs[1] = driver::InstalledSpring{0.0, std::nullopt, true};
  const CheckOutcome elastic_vs_rigid = CheckSprings(TestHello(), dispatch);
  EXPECT_EQ(elastic_vs_rigid.code, kRefusedSprings);
  EXPECT_TRUE(Mentions(elastic_vs_rigid, "wants rigid")) << elastic_vs_rigid.reason;

  driver::Hello rigid = TestHello();
  rigid.springs[1] = driver::InstalledSpring{0.0, std::nullopt, true};
  const CheckOutcome both = CheckSprings(rigid, dispatch);
  ASSERT_TRUE(both.accepted) << both.reason;
  EXPECT_EQ(both.stiffness_mismatch[1], 0.0);
}

TEST(DispatchCheckTest, StiffnessMismatchOfZeroAndRigidSprings) {
  const driver::InstalledSpring zero{0.0, std::nullopt, false};
  const driver::InstalledSpring some{1.0, std::nullopt, false};
  const driver::InstalledSpring rigid{0.0, std::nullopt, true};
  EXPECT_EQ(StiffnessMismatch(zero, zero), 0.0);
  EXPECT_TRUE(std::isinf(StiffnessMismatch(some, zero)));
  EXPECT_TRUE(std::isinf(StiffnessMismatch(rigid, some)));
  EXPECT_DOUBLE_EQ(StiffnessMismatch(some, driver::InstalledSpring{2.0, std::nullopt, false}), 0.5);
}

TEST(DispatchCheckTest, ComparesPeaPreloadsWithinTheirTolerance) {
  driver::Hello hello = TestHello();
  hello.actuator = "pea";
  hello.springs[0].preload = 0.10;
  driver::Dispatch dispatch = TestDispatch("e");
  dispatch.actuator = "pea";
  dispatch.springs[0].preload = 0.12;
  EXPECT_TRUE(CheckSprings(hello, dispatch).accepted);
  dispatch.springs[0].preload = 0.30;
  const CheckOutcome outcome = CheckSprings(hello, dispatch);
  EXPECT_EQ(outcome.code, kRefusedSprings);
  EXPECT_TRUE(Mentions(outcome, "preload")) << outcome.reason;
  CheckTolerances loose;
  loose.preload = 0.5;
  EXPECT_TRUE(CheckSprings(hello, dispatch, loose).accepted);
}

TEST(DispatchCheckTest, TheDefaultCheckRunsEveryCheckInOrder) {
  TestArm arm;
  EXPECT_TRUE(arm.CheckDispatch(TestDispatch("e", 2, 10.0)).accepted);
  EXPECT_EQ(arm.CheckDispatch(TestDispatch("e", 3)).code, kRefusedJointCount);
  driver::Dispatch far = TestDispatch("e", 2, 30.0);
  far.q[0][0] = 5.0;  // limits are checked before springs
  EXPECT_EQ(arm.CheckDispatch(far).code, kRefusedLimits);
  EXPECT_EQ(arm.CheckDispatch(TestDispatch("e", 2, 30.0)).code, kRefusedSprings);
  EXPECT_EQ(arm.set_springs_calls(), 0);
}

TEST(DispatchCheckTest, AnAdjustableArmIsSetThenReadBack) {
  TestArm arm;
  arm.SetAdjustable(true);
  const CheckOutcome set = arm.CheckDispatch(TestDispatch("e", 2, 30.0));
  ASSERT_TRUE(set.accepted) << set.reason;
  EXPECT_EQ(set.stiffness_mismatch, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(arm.set_springs_calls(), 1);
  // Limits fail before the arm is asked to move its springs.
  driver::Dispatch far = TestDispatch("e", 2, 40.0);
  far.q[0][0] = 5.0;
  EXPECT_EQ(arm.CheckDispatch(far).code, kRefusedLimits);
  EXPECT_EQ(arm.set_springs_calls(), 1);

  arm.can_set_springs = false;
  const CheckOutcome cannot = arm.CheckDispatch(TestDispatch("e", 2, 40.0));
  EXPECT_EQ(cannot.code, kRefusedSprings);
  EXPECT_TRUE(Mentions(cannot, "could not set")) << cannot.reason;
}

// Safe dispatch on the arm (issue 15): an arm that announces its model refuses, before anything
// moves, a dispatch for another robot ("model", the fields named); within the tolerance, or with
// no model announced, it goes on to the other checks.
TEST(DispatchCheckTest, AnArmWithAModelRefusesADispatchForAnotherRobot) {
  driver::Hello hello = TestHello();
  const driver::Dispatch dispatch = TestDispatch("e");
  EXPECT_TRUE(CheckModel(hello, dispatch).accepted);  // no model: nothing to compare
  nlohmann::json model = {{"robot", dispatch.robot}};
  model["robot"]["links"][1]["length"] = 0.1;
  hello.model = model;
  const CheckOutcome outcome = CheckModel(hello, dispatch);
  EXPECT_FALSE(outcome.accepted);
  EXPECT_EQ(outcome.code, kRefusedModel);
  EXPECT_TRUE(Mentions(outcome, "robot/links/1/length (link 2): the arm has 0.1, the job 0.3"))
      << outcome.reason;
  // The default CheckDispatch makes it, before springs are set.
  TestArm arm(hello);
  arm.can_set_springs = true;
  const CheckOutcome composed = arm.CheckDispatch(dispatch);
  EXPECT_EQ(composed.code, kRefusedModel) << composed.reason;
  // Within the tolerance (1 % against 2 %) the dispatch is the arm's.
  model["robot"]["links"][1]["length"] = 0.303;
  hello.model = model;
  EXPECT_TRUE(CheckModel(hello, dispatch).accepted);
  hello.model_tolerance = 0.005;
  EXPECT_FALSE(CheckModel(hello, dispatch).accepted);
}

}  // namespace
}  // namespace springtune::drivers::testing
