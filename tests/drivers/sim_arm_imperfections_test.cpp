// The real world's imperfections move the measured figures the way a lab would see them.
// - A spring 20 % off the value it was optimised for (the motor reference is not re-planned:
//   the lab does not know). Stiffer costs more J2 on the SEA arm (J2-optimal springs), and
//   either way on the PEA arm, whose motor holds the links on q_d. A softer series spring
//   behind a motor that follows θ_d leaves the links short of q_d instead: the arm does less
//   than the task, so its J2 may even fall; what rises is the tracking error and the end
//   effector's distance from the pick and place points (paper Table IV's last rows).
// - Coulomb friction at the joints raises J1 where the motor drives the link (PEA, rigid): the
//   motors feed the friction's work on top. Behind a series spring it depends on the link
//   (see CoulombFrictionOnSeaLinks).
// - Sensor noise raises J2 (the PD turns it into torque) and is reproducible with its seed.
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>
#include <vector>

#include "sim_arm_fixtures.hpp"
#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {
namespace {

// Long enough after the start for the lightly damped first link to settle (cycle_change).
SimArmOptions Settled() {
  SimArmOptions o;
  o.cycles = 6;
  o.warmup_cycles = 4;
  return o;
}

void Print(const char* label, const SimArmSummary& s) {
  std::printf("%-28s %s; cycle change %.1e\n", label, s.BriefReport().c_str(), s.cycle_change);
  for (const WaypointReport& w : s.waypoints) {
    std::printf("%-28s waypoint at t = %.4f s: distance %.3g cm\n", "", w.time, 100.0 * w.distance);
  }
}

// The pick and place points of a fourier example: the end effector at t = 0 and T/2.
void AddPickAndPlace(const proto::Task& task, ArmReference* reference) {
  for (double t : {0.0, 0.5 * task.trajectory.period}) {
    reference->waypoints.push_back(
        WaypointFromJoints(task.robot, t, EvaluateAt(task.trajectory, t).col(0)));
  }
}

SimArmSummary WithStiffnessError(const fixtures::SolvedExample& ex, double error) {
  ArmReference reference = ex.setup.reference;
  AddPickAndPlace(ex.task, &reference);
  SimArmOptions o = Settled();
  o.stiffness_error = error;
  const SimArmSummary s = SimulateArm(ex.setup.model, reference, o);
  EXPECT_TRUE(s.ok()) << s.BriefReport();
  EXPECT_LT(s.cycle_change, 1e-3) << "not at steady state";
  EXPECT_NEAR(s.joints[0].stiffness, (1.0 + error) * ex.setup.model.joints[0].spring.stiffness,
              1e-15);
  return s;
}

TEST(Imperfections, StiffnessOffByTwentyPercent) {
  const fixtures::SolvedExample sea = fixtures::SolveExample("table2_sea_j2.json");
  const SimArmSummary ideal = WithStiffnessError(sea, 0.0);
  const SimArmSummary stiffer = WithStiffnessError(sea, 0.2);
  const SimArmSummary softer = WithStiffnessError(sea, -0.2);
  Print("table2_sea_j2", ideal);
  Print("  K +20 %", stiffer);
  Print("  K -20 %", softer);
  EXPECT_GT(stiffer.indices.J2, ideal.indices.J2 * 1.01);
  for (const SimArmSummary* off : {&stiffer, &softer}) {
    EXPECT_GT(off->joints[1].tracking_rms, 0.01);  // rad: the links leave q_d
    EXPECT_GT(off->waypoints[0].distance + off->waypoints[1].distance, 0.005);  // m
    EXPECT_LT(ideal.waypoints[0].distance + ideal.waypoints[1].distance, 1e-6);
  }

  const fixtures::SolvedExample pea = fixtures::SolveExample("pea_vertical.json");
  const SimArmSummary pea_ideal = WithStiffnessError(pea, 0.0);
  Print("pea_vertical", pea_ideal);
  for (double error : {-0.2, 0.2}) {
    const SimArmSummary off = WithStiffnessError(pea, error);
    Print(error < 0 ? "  K -20 %" : "  K +20 %", off);
    EXPECT_GT(off.indices.J2, pea_ideal.indices.J2 * 1.01) << error;
  }
}

SimArmSummary WithFriction(const SimArmModel& model, const ArmReference& reference,
                           std::vector<double> coulomb, const char* label) {
  SimArmOptions o = Settled();
  o.coulomb_friction = std::move(coulomb);
  const SimArmSummary s = SimulateArm(model, reference, o);
  EXPECT_TRUE(s.ok()) << s.BriefReport();
  Print(label, s);
  return s;
}

// Where the motor drives the link (PEA, rigid), its loop holds the link on q_d through the
// friction and pays for it: J1 rises, the tracking barely moves.
TEST(Imperfections, CoulombFrictionRaisesJ1WhereTheMotorDrivesTheLink) {
  const fixtures::SolvedExample pea = fixtures::SolveExample("pea_vertical.json");
  const fixtures::SolvedExample sea = fixtures::SolveExample("table2_sea_j1.json");
  const std::vector<SpringSetting> rigid(2, SpringSetting{kInfinity, 0.0});
  const SimArmModel rigid_model = MakeSimArmModel(sea.task.robot, sea.task.actuation, rigid);
  const ArmReference rigid_reference =
      PlanReference(sea.task.robot, sea.task.actuation, sea.task.trajectory, rigid);
  struct Arm {
    const char* label;
    const SimArmModel& model;
    const ArmReference& reference;
  };
  for (const Arm& arm : {Arm{"pea_vertical", pea.setup.model, pea.setup.reference},
                         Arm{"table2 rigid", rigid_model, rigid_reference}}) {
    const SimArmSummary ideal = WithFriction(arm.model, arm.reference, {}, arm.label);
    const SimArmSummary rough =
        WithFriction(arm.model, arm.reference, {0.02, 0.002}, "  friction 20, 2 mN·m");
    EXPECT_GT(rough.indices.J1, ideal.indices.J1 * 1.01) << arm.label;
    EXPECT_GT(rough.indices.JT, ideal.indices.JT) << arm.label;
    EXPECT_GT(rough.joints[0].tracking_rms, 100.0 * ideal.joints[0].tracking_rms + 1e-9);
    EXPECT_LT(rough.joints[0].tracking_rms, 0.02) << arm.label;
  }
}

// Behind a series spring the link is not position controlled: the motor follows θ_d and the
// link follows the spring. Friction on the light second link, which the spring drives well
// above its own resonance, is paid for by the motor: J1 rises. On the first link, which the
// optimal spring drives near its resonance (√(K/M11) ≈ 7 rad/s against 4.5 rad/s), friction
// detunes the resonance and the link falls short of q_d: the arm does less than the task and J1
// falls with it; what shows the friction there is the tracking error and the waypoints.
TEST(Imperfections, CoulombFrictionOnSeaLinks) {
  const fixtures::SolvedExample sea = fixtures::SolveExample("table2_sea_j1.json");
  ArmReference reference = sea.setup.reference;
  AddPickAndPlace(sea.task, &reference);
  const SimArmSummary ideal = WithFriction(sea.setup.model, reference, {}, "table2_sea_j1");
  const SimArmSummary second =
      WithFriction(sea.setup.model, reference, {0.0, 0.002}, "  friction joint 2, 2 mN·m");
  EXPECT_GT(second.indices.J1, ideal.indices.J1 * 1.01);
  EXPECT_GT(second.indices.JT, ideal.indices.JT);
  const SimArmSummary first =
      WithFriction(sea.setup.model, reference, {0.01, 0.0}, "  friction joint 1, 10 mN·m");
  EXPECT_GT(first.joints[0].tracking_rms, 0.05);
  EXPECT_GT(first.waypoints[0].distance, 0.002);
  EXPECT_LT(first.indices.J1, ideal.indices.J1);
}

TEST(Imperfections, SensorNoiseRaisesJ2AndIsReproducibleWithItsSeed) {
  const fixtures::SolvedExample ex = fixtures::SolveExample("table2_sea_j1.json");
  const SimArmSummary ideal = SimulateArm(ex.setup.model, ex.setup.reference);
  SimArmOptions o;
  o.position_noise_std = 3e-4;
  o.velocity_noise_std = 3e-3;
  o.noise_seed = 7;
  const SimArmSummary a = SimulateArm(ex.setup.model, ex.setup.reference, o);
  const SimArmSummary b = SimulateArm(ex.setup.model, ex.setup.reference, o);
  o.noise_seed = 8;
  const SimArmSummary c = SimulateArm(ex.setup.model, ex.setup.reference, o);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  Print("table2_sea_j1", ideal);
  Print("  noise, seed 7", a);
  Print("  noise, seed 8", c);
  EXPECT_EQ(a.indices.J1, b.indices.J1);
  EXPECT_EQ(a.indices.J2, b.indices.J2);
  EXPECT_EQ(a.indices.JT, b.indices.JT);
  EXPECT_EQ(a.current_rms_total, b.current_rms_total);
  EXPECT_EQ(a.joints[1].tracking_max, b.joints[1].tracking_max);
  EXPECT_NE(a.indices.J2, c.indices.J2);
  EXPECT_GT(a.indices.J2, ideal.indices.J2 * 1.01);
  EXPECT_GT(c.indices.J2, ideal.indices.J2 * 1.01);
}

}  // namespace
}  // namespace springtune::drivers
