// The simulated arm against the solver (issue 5 "Tests"): with ideal settings (exact springs,
// no noise, no friction) the indices measured on the simulated arm, from its current and motor
// speed, agree with the result document's predicted `indices` within 2 %, for SEA (J1- and
// J2-optimal springs of paper Table II) and for a vertical PEA arm; and the fixed-step RK4 is
// fine enough that halving the step moves the measured indices by under 0.1 %, on the ideal arm
// and on one with a spring 20 % off and Coulomb friction (where the PD really works).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "sim_arm_fixtures.hpp"
#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {
namespace {

using fixtures::RelativeDifference;
using fixtures::SolveExample;

class PredictionTest : public ::testing::TestWithParam<const char*> {};

TEST_P(PredictionTest, IdealArmMeasuresThePredictedIndices) {
  const fixtures::SolvedExample ex = SolveExample(GetParam());
  const nlohmann::json& predicted = ex.result["indices"];
  const SimArmSummary s = SimulateArm(ex.setup.model, ex.setup.reference);
  ASSERT_TRUE(s.ok()) << s.BriefReport();
  std::printf("%-22s %s\n", GetParam(), s.BriefReport().c_str());
  const double p[3] = {predicted["J1"].get<double>(), predicted["J2"].get<double>(),
                       predicted["JT"].get<double>()};
  const double m[3] = {s.indices.J1, s.indices.J2, s.indices.JT};
  const char* names[3] = {"J1", "J2", "JT"};
  for (int i = 0; i < 3; ++i) {
    const double rel = RelativeDifference(m[i], p[i]);
    std::printf("  %s predicted %.8g measured %.8g  rel. diff %.2e\n", names[i], p[i], m[i], rel);
    EXPECT_LT(rel, 0.02) << names[i];
  }
  // The arm really follows the reference: the links within a micro-radian of q_d.
  for (std::size_t j = 0; j < s.joints.size(); ++j) {
    std::printf("  joint %zu: I_RMS %.6g A, tracking rms %.3g rad, max %.3g rad\n", j,
                s.joints[j].current_rms, s.joints[j].tracking_rms, s.joints[j].tracking_max);
    EXPECT_LT(s.joints[j].tracking_max, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Examples, PredictionTest,
                         ::testing::Values("table2_sea_j1.json", "table2_sea_j2.json",
                                           "pea_vertical.json"));

// Largest relative change of J1, J2, JT when the step is halved.
double HalvingChange(const SimArmModel& model, const ArmReference& reference, SimArmOptions options,
                     const char* label) {
  const SimArmSummary coarse = SimulateArm(model, reference, options);
  EXPECT_TRUE(coarse.ok()) << coarse.BriefReport();
  options.steps_per_cycle = 2 * coarse.steps_per_cycle;
  const SimArmSummary fine = SimulateArm(model, reference, options);
  EXPECT_TRUE(fine.ok()) << fine.BriefReport();
  const double change = std::max({RelativeDifference(coarse.indices.J1, fine.indices.J1),
                                  RelativeDifference(coarse.indices.J2, fine.indices.J2),
                                  RelativeDifference(coarse.indices.JT, fine.indices.JT)});
  std::printf(
      "%-34s %d -> %d steps/cycle: J1 %.8g -> %.8g, J2 %.8g -> %.8g, JT %.8g -> %.8g;"
      " largest change %.2e\n",
      label, coarse.steps_per_cycle, fine.steps_per_cycle, coarse.indices.J1, fine.indices.J1,
      coarse.indices.J2, fine.indices.J2, coarse.indices.JT, fine.indices.JT, change);
  return change;
}

TEST(StepHalving, ChangesTheIndicesByUnderOneTenthOfAPercent) {
  const fixtures::SolvedExample sea = SolveExample("table2_sea_j1.json");
  EXPECT_LT(HalvingChange(sea.setup.model, sea.setup.reference, {}, "table2_sea_j1 ideal"), 1e-3);
  SimArmOptions real;
  real.stiffness_error = 0.2;
  real.coulomb_friction = {0.02, 0.002};
  real.cycles = 4;
  real.warmup_cycles = 2;
  EXPECT_LT(
      HalvingChange(sea.setup.model, sea.setup.reference, real, "table2_sea_j1 K +20 %, friction"),
      1e-3);
  // Rigid transmissions: the motor drives the links directly, the fewest steps of the lot.
  const std::vector<SpringSetting> rigid(2, SpringSetting{kInfinity, 0.0});
  EXPECT_LT(
      HalvingChange(MakeSimArmModel(sea.task.robot, sea.task.actuation, rigid),
                    PlanReference(sea.task.robot, sea.task.actuation, sea.task.trajectory, rigid),
                    {}, "table2_sea_j1 rigid"),
      1e-3);
  const fixtures::SolvedExample pea = SolveExample("pea_vertical.json");
  EXPECT_LT(
      HalvingChange(pea.setup.model, pea.setup.reference, real, "pea_vertical K +20 %, friction"),
      1e-3);
}

}  // namespace
}  // namespace springtune::drivers
