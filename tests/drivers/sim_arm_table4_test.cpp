// The paper's Table IV ordering, reproduced on the simulated arm: the Table II trajectory
// (examples/table2_sea_j1.json, q1 = 0.45 cos 4.5t + 1.5, q2 = 1.5 cos 4.5t + 0.1) run with the
// J1-optimal springs, softer ones (0.4×), stiffer ones (3×) and rigid transmissions. For each
// the motor reference is re-planned for the installed spring (θ = q + f/K, τ = a + b/K; rigid:
// θ = q), so the links follow the same q in all four cases; the optimal springs must then give
// the lowest J1 and the lowest total I_RMS (paper §VII: "with the optimal joint stiffness the
// I_RMS is always lower than for the rest of the cases"). Each case's measured J1 is also checked
// against the solver's prediction for that spring, and the end effector against the pick and
// place points Q1 = p(q_d(0)), Q2 = p(q_d(T/2)).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "sim_arm_fixtures.hpp"
#include "springtune/core/actuation.hpp"
#include "springtune/core/indices.hpp"
#include "springtune/drivers/arm_reference.hpp"
#include "springtune/drivers/sim_arm.hpp"

namespace springtune::drivers {
namespace {

struct Case {
  std::string label;
  double factor;  // × the optimal stiffness; +∞: rigid
};

IndexSet Predicted(const proto::Task& task, const std::vector<SpringSetting>& springs) {
  const std::vector<JointSignals> signals =
      ComputeJointSignals(task.robot, task.actuation, task.trajectory, 512);
  IndexSet total;
  for (std::size_t j = 0; j < signals.size(); ++j) {
    total += JointIndices(signals[j], task.actuation.type, task.actuation.joints[j], springs[j]);
  }
  return total;
}

TEST(TableIV, OptimalSpringsHaveTheLowestJ1AndCurrent) {
  proto::Task task = fixtures::LoadTask("table2_sea_j1.json");
  // I_RMS needs a motor model; the example has one, else the contract's example motor.
  for (JointActuator& joint : task.actuation.joints) {
    if (!joint.motor) joint.motor = MotorModel{3.69, 0.0184, 186.0, 0.0};
  }
  const nlohmann::json result = fixtures::SolveResult(task);
  std::vector<double> optimal;
  for (const nlohmann::json& k : result["stiffness"]) optimal.push_back(k.get<double>());
  ASSERT_EQ(optimal.size(), 2u);

  const double T = task.trajectory.period;
  const Eigen::MatrixXd q0 = EvaluateAt(task.trajectory, 0.0);
  const Eigen::MatrixXd q1 = EvaluateAt(task.trajectory, 0.5 * T);
  const std::vector<CartesianWaypoint> waypoints = {
      WaypointFromJoints(task.robot, 0.0, q0.col(0)),
      WaypointFromJoints(task.robot, 0.5 * T, q1.col(0))};

  const std::vector<Case> cases = {
      {"optimal", 1.0}, {"softer 0.4x", 0.4}, {"stiffer 3x", 3.0}, {"rigid", kInfinity}};
  std::vector<SimArmSummary> runs;
  std::printf("%-12s %10s %10s %10s %9s %9s %12s %12s\n", "case", "J1", "J1 pred.", "I_RMS [A]",
              "K1", "K2", "d(Q1) [cm]", "d(Q2) [cm]");
  for (const Case& c : cases) {
    std::vector<SpringSetting> springs;
    for (double k : optimal) springs.push_back({k * c.factor, 0.0});
    ArmReference reference = PlanReference(task.robot, task.actuation, task.trajectory, springs);
    reference.waypoints = waypoints;
    const SimArmSummary s =
        SimulateArm(MakeSimArmModel(task.robot, task.actuation, springs), reference);
    ASSERT_TRUE(s.ok()) << c.label << ": " << s.BriefReport();
    const IndexSet predicted = Predicted(task, springs);
    std::printf("%-12s %10.5f %10.5f %10.4f %9.4g %9.4g %12.3g %12.3g\n", c.label.c_str(),
                s.indices.J1, predicted.J1, s.current_rms_total, springs[0].stiffness,
                springs[1].stiffness, 100.0 * s.waypoints[0].distance,
                100.0 * s.waypoints[1].distance);
    EXPECT_LT(fixtures::RelativeDifference(s.indices.J1, predicted.J1), 0.02) << c.label;
    // Re-planned for its spring, every case moves the links along the same q_d.
    for (const JointReport& j : s.joints) EXPECT_LT(j.tracking_max, 1e-6) << c.label;
    for (const WaypointReport& w : s.waypoints) EXPECT_LT(w.distance, 1e-6) << c.label;
    runs.push_back(s);
  }
  for (std::size_t i = 1; i < runs.size(); ++i) {
    EXPECT_LT(runs[0].indices.J1, runs[i].indices.J1) << cases[i].label;
    EXPECT_LT(runs[0].current_rms_total, runs[i].current_rms_total) << cases[i].label;
  }
  // Per joint the paper saw the same; here joint 2's current is lowest with a spring softer
  // than its J1 optimum (I_RMS follows J2, whose optimum for joint 2 sits at K_min), so only
  // the totals are asserted. Printed for the record.
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::printf("%-12s I_RMS per joint %.5f %.5f A\n", cases[i].label.c_str(),
                runs[i].joints[0].current_rms, runs[i].joints[1].current_rms);
  }
}

}  // namespace
}  // namespace springtune::drivers
