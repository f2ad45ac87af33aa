// The co-optimisation: the paper's Table III task, a Cartesian pick-and-place, a three-link
// arm, a vertical PEA, JT with a high gear ratio; the infeasible cases with their messages;
// progress and cancellation; a spatial chain (a robot from URDF) through Cartesian [x, y, z]
// waypoints. The derivatives the optimiser is handed are tested directly, against central
// differences: cooptimization_objective_test.cpp and waypoint_kinematics_test.cpp.
#include "springtune/core/trajectory_optimizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

#include "springtune/core/kinematics.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "test_arms.hpp"
#include "test_robots.hpp"

namespace springtune {
namespace {

constexpr double kPi = 3.14159265358979323846;

Waypoint JointWaypoint(double t, Eigen::VectorXd q, bool rest = true) {
  Waypoint w;
  w.time = t;
  w.q = std::move(q);
  w.rest = rest;
  return w;
}

Waypoint PointWaypoint(double t, double x, double y, Elbow elbow = Elbow::kUp) {
  Waypoint w;
  w.time = t;
  w.point = Eigen::Vector3d(x, y, 0.0);
  w.elbow = elbow;
  w.rest = true;
  return w;
}

// Table III: T = 2π, q(0) = (1.4, −1.7), q(T/2) = (1.6, 1.7), at rest at both.
TrajectoryTask TableIII() {
  TrajectoryTask task;
  task.period = 2 * kPi;
  task.waypoints = {JointWaypoint(0.0, Eigen::Vector2d(1.4, -1.7)),
                    JointWaypoint(kPi, Eigen::Vector2d(1.6, 1.7))};
  return task;
}

void ExpectWaypointsMet(const ArmModel& arm, const FourierTrajectory& traj,
                        const TrajectoryTask& task) {
  for (const Waypoint& w : task.waypoints) {
    const Eigen::MatrixXd at = EvaluateAt(traj, w.time);
    if (w.q) {
      for (int j = 0; j < arm.dof(); ++j) EXPECT_NEAR(at(j, 0), (*w.q)(j), 1e-6);
    } else {
      const Eigen::VectorXd q = at.col(0);
      const auto p = ForwardKinematics(arm, q.data());
      EXPECT_NEAR(p[0], (*w.point)[0], 1e-6);
      EXPECT_NEAR(p[1], (*w.point)[1], 1e-6);
    }
    if (w.rest) {
      for (int j = 0; j < arm.dof(); ++j) EXPECT_NEAR(at(j, 1), 0.0, 1e-6);
    }
  }
}

TEST(OptimizeTrajectory, TableIIIBeatsTheSinusoidAndItsSpringsAreTheClosedForm) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  const TrajectoryTask task = TableIII();
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, task);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  EXPECT_TRUE(r.summary.status == OptimizeStatus::kSolved ||
              r.summary.status == OptimizeStatus::kAcceptable)
      << r.summary.BriefReport();
  ASSERT_TRUE(r.has_sinusoid);
  EXPECT_LE(r.summary.constraint_violation, 1e-6);
  ExpectWaypointsMet(arm, r.trajectory, task);
  ExpectWaypointsMet(arm, r.sinusoid, task);
  EXPECT_EQ(r.sinusoid.harmonics(), 1);
  EXPECT_GT(r.summary.harmonics, 1);
  // The optimised trajectory, with its own springs, costs less than the best sinusoid.
  const StiffnessSolution opt = SolveStiffness(arm, act, CostIndex::kJ2, r.trajectory);
  const StiffnessSolution sin = SolveStiffness(arm, act, CostIndex::kJ2, r.sinusoid);
  EXPECT_LT(opt.indices.J2, sin.indices.J2 * (1 - 1e-3));
  // The K reported equals the closed form recomputed from the trajectory's samples.
  const TrajectorySamples samples = SampleSolution(arm, act, r.trajectory, opt.springs, 256);
  const FourierTrajectory back = FourierFromSamples(r.trajectory.period, samples.q, -1);
  const StiffnessSolution again = SolveStiffness(arm, act, CostIndex::kJ2, back);
  for (int j = 0; j < 2; ++j) {
    EXPECT_NEAR(again.springs[j].stiffness, opt.springs[j].stiffness,
                1e-9 * opt.springs[j].stiffness);
  }
  // The summary's objective is the optimiser's own evaluation of the same thing.
  EXPECT_NEAR(r.summary.objective, opt.indices.J2, 1e-6 * opt.indices.J2);
}

TEST(OptimizeTrajectory, CartesianPickAndPlace) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  TrajectoryTask task;
  task.period = 2 * kPi;
  task.waypoints = {PointWaypoint(0.0, 0.1125, 0.069), PointWaypoint(kPi, -0.1017, 0.0842)};
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, task);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  ExpectWaypointsMet(arm, r.trajectory, task);
  EXPECT_LE(r.summary.objective, r.summary.sinusoid_objective);
}

// A vertical three-link arm through two Cartesian points at rest, joints within ±3 rad.
TrajectoryTask ThreeLinkTask() {
  TrajectoryTask task;
  task.period = 2.0;
  task.waypoints = {PointWaypoint(0.0, 0.45, 0.2), PointWaypoint(1.0, 0.1, 0.5)};
  task.joint_limits.assign(3, JointLimit{-3.0, 3.0});
  return task;
}

TEST(OptimizeTrajectory, ThreeLinkArmWithCartesianWaypointsAndLimits) {
  const ArmModel arm = testing::ThreeLinkArm(Plane::kVertical);
  const Actuation act = testing::SeaActuation(3, 1.0, 200.0, 0.05);
  const TrajectoryTask task = ThreeLinkTask();
  OptimizeOptions options;
  options.max_harmonics = 4;
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, task, options);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  ExpectWaypointsMet(arm, r.trajectory, task);
  const Kinematics kin = SampleKinematics(r.trajectory, 512);
  EXPECT_LE(kin.d[0].cwiseAbs().maxCoeff(), 3.0 + 1e-3);  // limits hold on a finer grid too
  if (r.has_sinusoid) {
    EXPECT_LE(r.summary.objective, r.summary.sinusoid_objective);
  }
}

TEST(OptimizeTrajectory, VerticalPeaPreloadCarriesGravity) {
  const ArmModel arm = testing::PaperArm(Plane::kVertical);
  const Actuation act = testing::PeaActuation(2, 0.0, 2.0, -3.2, 3.2);
  TrajectoryTask task;
  task.period = 2 * kPi;
  task.waypoints = {JointWaypoint(0.0, Eigen::Vector2d(1.0, 0.2)),
                    JointWaypoint(kPi, Eigen::Vector2d(1.5, -0.3))};
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, task);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  ExpectWaypointsMet(arm, r.trajectory, task);
  EXPECT_LE(r.summary.objective, r.summary.sinusoid_objective * (1 + 1e-12));
  const StiffnessSolution s = SolveStiffness(arm, act, CostIndex::kJ2, r.trajectory);
  EXPECT_GT(s.savings_vs_rigid, 0.5);  // the springs hold the weight that rigid motors carry
}

TEST(OptimizeTrajectory, EnergyWithoutRecoveryAndAHighGearRatio) {
  const ArmModel arm = testing::PaperArm();
  Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  for (JointActuator& a : act.joints) a.motor = MotorModel{3.69, 0.0184, 500.0, 0.0};
  const TrajectoryTask task = TableIII();
  OptimizeOptions options;
  options.max_harmonics = 5;
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJT, task, options);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  ExpectWaypointsMet(arm, r.trajectory, task);
  const double jt = SolveStiffness(arm, act, CostIndex::kJT, r.trajectory).indices.JT;
  const double jt_sin = SolveStiffness(arm, act, CostIndex::kJT, r.sinusoid).indices.JT;
  EXPECT_LE(jt, jt_sin * (1 + 1e-3));  // the exact JT, not only the smoothed one
}

TEST(OptimizeTrajectory, InfeasibleTasksSaySo) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  struct Case {
    TrajectoryTask task;
    std::string expect;
  };
  std::vector<Case> cases;
  {
    TrajectoryTask t = TableIII();
    t.waypoints[1] = PointWaypoint(kPi, 0.25, 0.0);  // beyond l1 + l2 = 0.2 m
    cases.push_back({t, "out of reach"});
  }
  {
    TrajectoryTask t = TableIII();
    t.waypoints.push_back(JointWaypoint(0.0, Eigen::Vector2d(0.0, 0.0)));
    cases.push_back({t, "waypoint 3: contradicts waypoint 1"});
  }
  {
    TrajectoryTask t = TableIII();
    t.joint_limits = {JointLimit{-3, 3}, JointLimit{-1.5, 1.5}};  // q2 = ±1.7 at the waypoints
    cases.push_back({t, "outside its limits"});
  }
  {
    TrajectoryTask t = TableIII();
    t.waypoints[1].time = 7.0;  // after the period
    cases.push_back({t, "outside one period"});
  }
  for (const Case& c : cases) {
    const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, c.task);
    EXPECT_EQ(r.summary.status, OptimizeStatus::kInfeasible) << c.expect;
    EXPECT_FALSE(r.summary.usable());
    EXPECT_NE(r.summary.message.find(c.expect), std::string::npos) << r.summary.message;
  }
  // Three rest waypoints cannot be met by one harmonic.
  TrajectoryTask t = TableIII();
  t.waypoints.push_back(JointWaypoint(kPi / 2, Eigen::Vector2d(1.5, 0.0)));
  OptimizeOptions one;
  one.harmonics = 1;
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, t, one);
  EXPECT_EQ(r.summary.status, OptimizeStatus::kInfeasible);
  EXPECT_NE(r.summary.message.find("passes through the waypoints"), std::string::npos)
      << r.summary.message;
}

// Waypoints at one time are compared once (FindWaypointConflict, the parser's check too) with
// one tolerance: a second q(0) off by twice kSameWaypointPosition contradicts the first, one off
// by half of it is the same waypoint (merged: the task solves); a q with its tip at a point on
// the other elbow branch contradicts it, on the point's own branch it is the same waypoint.
TEST(OptimizeTrajectory, WaypointsAtOneTimeAgreeToTheStatedTolerance) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  const Eigen::Vector2d q0(1.4, -1.7);
  auto solve_with = [&](const Waypoint& second) {
    TrajectoryTask t = TableIII();
    t.waypoints.push_back(second);
    return OptimizeTrajectory(arm, act, CostIndex::kJ2, t).summary;
  };
  const Eigen::Vector2d nudge(0.0, 1.0);
  const OptimizeSummary past =
      solve_with(JointWaypoint(0.0, q0 + 2.0 * kSameWaypointPosition * nudge));
  EXPECT_EQ(past.status, OptimizeStatus::kInfeasible);
  EXPECT_NE(past.message.find("waypoint 3: contradicts waypoint 1"), std::string::npos)
      << past.message;
  const OptimizeSummary within =
      solve_with(JointWaypoint(0.0, q0 + 0.5 * kSameWaypointPosition * nudge));
  EXPECT_TRUE(within.usable()) << within.BriefReport();

  const Eigen::Vector3d tip = TipPosition(arm, Eigen::VectorXd(q0));
  // q2 = −1.7 < 0 with the tip at x > 0: InverseKinematics2's "up" branch.
  const OptimizeSummary other = solve_with(PointWaypoint(0.0, tip.x(), tip.y(), Elbow::kDown));
  EXPECT_EQ(other.status, OptimizeStatus::kInfeasible);
  EXPECT_NE(other.message.find("contradicts waypoint 1"), std::string::npos) << other.message;
  const OptimizeSummary same = solve_with(PointWaypoint(0.0, tip.x(), tip.y(), Elbow::kUp));
  EXPECT_TRUE(same.usable()) << same.BriefReport();
}

TEST(OptimizeTrajectory, ProgressIsReportedAndAStopReturnsPromptly) {
  const ArmModel arm = testing::PaperArm();
  const Actuation act = testing::SeaActuation(2, 0.05, 0.82);
  std::vector<IterationInfo> seen;
  OptimizeOptions options;
  options.harmonics = 7;
  options.on_iteration = [&](const IterationInfo& info) {
    seen.push_back(info);
    return seen.size() < 4;
  };
  const auto t0 = std::chrono::steady_clock::now();
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, TableIII(), options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.summary.status, OptimizeStatus::kStopped) << r.summary.BriefReport();
  EXPECT_EQ(seen.size(), 4u);
  EXPECT_LT(seconds, 1.0);
  for (const IterationInfo& i : seen) {
    EXPECT_EQ(i.harmonics, 7);
    EXPECT_TRUE(std::isfinite(i.objective));
  }
  // What was found before the stop still meets the waypoints.
  ASSERT_TRUE(r.summary.usable());
  ExpectWaypointsMet(arm, r.trajectory, TableIII());
}

// Peak |τ_j| and |ω_j| of a trajectory with its optimal springs, on a grid of M samples.
void PeakMotion(const ArmModel& arm, const Actuation& act, CostIndex index,
                const FourierTrajectory& traj, int M, Eigen::VectorXd* tau,
                Eigen::VectorXd* omega) {
  const StiffnessSolution sol = SolveStiffness(arm, act, index, traj);
  const TrajectorySamples s = SampleSolution(arm, act, traj, sol.springs, M);
  *tau = s.tau.cwiseAbs().rowwise().maxCoeff();
  *omega = s.omega.cwiseAbs().rowwise().maxCoeff();
}

TEST(OptimizeTrajectory, MotorTorqueAndSpeedLimitsHold) {
  struct Case {
    const char* name;
    ArmModel arm;
    Actuation act;
    TrajectoryTask task;
    bool speed;
  };
  TrajectoryTask pea_task;
  pea_task.period = 2 * kPi;
  pea_task.waypoints = {JointWaypoint(0.0, Eigen::Vector2d(1.0, 0.2)),
                        JointWaypoint(kPi, Eigen::Vector2d(1.5, -0.3))};
  const std::vector<Case> cases = {
      {"sea torque", testing::PaperArm(), testing::SeaActuation(2, 1e-4, 0.82), TableIII(), false},
      {"sea speed", testing::PaperArm(), testing::SeaActuation(2, 1e-4, 0.82), TableIII(), true},
      {"pea torque", testing::PaperArm(Plane::kVertical),
       testing::PeaActuation(2, 0.0, 2.0, -3.2, 3.2), pea_task, false}};
  for (const Case& c : cases) {
    OptimizeOptions options;
    options.harmonics = 5;
    const OptimizeResult free = OptimizeTrajectory(c.arm, c.act, CostIndex::kJ2, c.task, options);
    ASSERT_TRUE(free.summary.usable()) << c.name;
    const int M = 128;  // the optimiser's grid for 5 harmonics
    Eigen::VectorXd tau, omega;
    PeakMotion(c.arm, c.act, CostIndex::kJ2, free.trajectory, M, &tau, &omega);
    // Limit joint 0 to 90 % of what the unconstrained optimum needs.
    TrajectoryTask limited = c.task;
    std::vector<double>& limits = c.speed ? limited.speed_limit : limited.torque_limit;
    limits = {0.9 * (c.speed ? omega(0) : tau(0)), kInfinity};
    const OptimizeResult r = OptimizeTrajectory(c.arm, c.act, CostIndex::kJ2, limited, options);
    ASSERT_TRUE(r.summary.usable()) << c.name << ": " << r.summary.BriefReport();
    ExpectWaypointsMet(c.arm, r.trajectory, limited);
    PeakMotion(c.arm, c.act, CostIndex::kJ2, r.trajectory, M, &tau, &omega);
    EXPECT_LE(c.speed ? omega(0) : tau(0), limits[0] * (1 + 1e-5)) << c.name;
    // The limit costs something: no better than the free optimum.
    EXPECT_GE(r.summary.objective, free.summary.objective * (1 - 1e-9)) << c.name;
  }
}

// A spatial chain through two tip points [x, y, z] at rest: three equality constraints each,
// with the exact Jacobian and Hessian of the tip (kinematics.hpp). The points are the tip at
// two configurations, so they are reachable; the optimum meets them and is at rest there.
TEST(OptimizeTrajectory, SpatialChainThroughCartesianPoints) {
  const RobotModel robot = testing::TiltedThreeLink();
  const Actuation act = testing::SeaActuation(3, 1.0, 500.0, 0.02);
  TrajectoryTask task;
  task.period = 2.0;
  for (const auto& [t, q] : {std::pair{0.0, Eigen::Vector3d(0.3, 0.4, -0.5)},
                             std::pair{1.0, Eigen::Vector3d(-0.4, 0.8, 0.2)}}) {
    Waypoint w;
    w.time = t;
    w.point = TipPosition(robot, q);
    w.rest = true;
    task.waypoints.push_back(w);
  }
  OptimizeOptions options;
  options.max_harmonics = 3;
  const OptimizeResult r = OptimizeTrajectory(robot, act, CostIndex::kJ2, task, options);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  EXPECT_TRUE(r.summary.status == OptimizeStatus::kSolved ||
              r.summary.status == OptimizeStatus::kAcceptable)
      << r.summary.BriefReport();
  EXPECT_LE(r.summary.objective, r.summary.sinusoid_objective);
  for (const Waypoint& w : task.waypoints) {
    const Eigen::MatrixXd at = EvaluateAt(r.trajectory, w.time);
    EXPECT_LE((TipPosition(robot, at.col(0)) - *w.point).norm(), 1e-6);
    EXPECT_LE(at.col(1).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// The paper's Table III arm with uniform-bar links (issue 14's), K in [1e-4, 10].
ArmModel UniformBarArm() {
  ArmModel arm;
  arm.plane = Plane::kHorizontal;
  const Link bar{0.10, 0.2, 0.05, 0.2 * 0.10 * 0.10 / 12.0, 0.01};
  arm.links = {bar, bar};
  return arm;
}

// The harmonic continuation (1, 3, 7, 10) and its stop, on Table III (its waypoints half a
// period apart, mirrored about (1.5, 0): half-wave symmetric, searched with odd harmonics only)
// and on the same waypoints 0.4 T apart (no symmetry). The automatic count must not stop
// where a fixed count does better by more than twice min_improvement, and the report of the
// objective by harmonic count must be the best met with at most that many.
TEST(OptimizeTrajectory, HarmonicContinuationOnASymmetricAndAnAsymmetricTask) {
  const ArmModel arm = UniformBarArm();
  const Actuation act = testing::SeaActuation(2, 1e-4, 10.0, 0.01);
  TrajectoryTask asymmetric = TableIII();
  asymmetric.waypoints[1].time = 0.4 * asymmetric.period;
  for (const auto& [name, task, symmetric] :
       {std::tuple{"symmetric", TableIII(), true}, std::tuple{"asymmetric", asymmetric, false}}) {
    const OptimizeResult automatic = OptimizeTrajectory(arm, act, CostIndex::kJ2, task);
    ASSERT_TRUE(automatic.summary.usable()) << name << ": " << automatic.summary.BriefReport();
    EXPECT_EQ(automatic.summary.status, OptimizeStatus::kSolved) << name;
    double best_fixed = kInfinity;
    for (int H = 1; H <= 10; ++H) {
      OptimizeOptions fixed;
      fixed.harmonics = H;
      const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJ2, task, fixed);
      if (r.summary.usable()) best_fixed = std::min(best_fixed, r.summary.objective);
    }
    EXPECT_LE(automatic.summary.objective, best_fixed * (1.0 + 2e-3)) << name;
    for (const IterationInfo& i : automatic.summary.history) {
      EXPECT_TRUE(i.harmonics == 1 || i.harmonics == 3 || i.harmonics == 7 || i.harmonics == 10)
          << name << ": a stage of " << i.harmonics << " harmonics";
    }
    const std::vector<double>& by_h = automatic.summary.objective_by_harmonics;
    ASSERT_GE(static_cast<int>(by_h.size()), automatic.summary.harmonics) << name;
    EXPECT_DOUBLE_EQ(by_h[automatic.summary.harmonics - 1], automatic.summary.objective) << name;
    for (std::size_t h = 1; h < by_h.size(); ++h) {
      if (std::isnan(by_h[h - 1])) continue;  // none met the task yet (no sinusoid: rest at 0.4 T)
      EXPECT_LE(by_h[h], by_h[h - 1]) << name;
    }
    for (const IterationInfo& i : automatic.summary.history) {
      if (i.harmonics > static_cast<int>(by_h.size()) || i.infeasibility > 1e-6) continue;
      EXPECT_LE(by_h[i.harmonics - 1], i.objective * (1.0 + 1e-9)) << name << " at " << i.iteration;
    }
    // The symmetric optimum has no even harmonic and the offset c; the other one has both.
    const FourierTrajectory& t = automatic.trajectory;
    double even = 0.0;
    for (int k = 1; k < t.harmonics(); k += 2) {
      even = std::max({even, t.cos_coeff.col(k).cwiseAbs().maxCoeff(),
                       t.sin_coeff.col(k).cwiseAbs().maxCoeff()});
    }
    if (symmetric) {
      EXPECT_LE(even, 1e-12) << name;
      EXPECT_NEAR(t.offset(0), 1.5, 1e-12);
      EXPECT_NEAR(t.offset(1), 0.0, 1e-12);
      // The optimum the issue asks for: at most the reference's best at 7 harmonics.
      EXPECT_LE(automatic.summary.objective, 8.945e-4);
    } else {
      EXPECT_GT(even, 1e-4) << name;
    }
  }
}

// The new lab's JT pick-and-place (examples/jt_pick_and_place_optimize.json): the exact JT
// of the optimum, with its springs, is below that of the best sinusoid, and the objective the
// optimiser reports is that exact JT (not the smoothed one it searched with).
TEST(OptimizeTrajectory, JtPickAndPlaceBeatsItsSinusoidExactly) {
  ArmModel arm;
  arm.plane = Plane::kVertical;
  arm.links = {Link{0.3, 1.2, 0.15, 0.009, 0.05},
               Link{0.25, 0.8, 0.125, 0.8 * 0.25 * 0.25 / 12, 0.03}};
  Actuation act = testing::SeaActuation(2, 1.0, 500.0, 0.05);
  act.joints[1].motor_inertia = 0.02;
  for (JointActuator& a : act.joints) a.motor = MotorModel{1.2, 0.05, 100.0, 0.3};
  TrajectoryTask task;
  task.period = 2.0;
  task.waypoints = {PointWaypoint(0.0, 0.35, -0.2), PointWaypoint(1.0, 0.05, 0.4)};
  const OptimizeResult r = OptimizeTrajectory(arm, act, CostIndex::kJT, task);
  ASSERT_TRUE(r.summary.usable()) << r.summary.BriefReport();
  EXPECT_EQ(r.summary.status, OptimizeStatus::kSolved) << r.summary.BriefReport();
  ASSERT_TRUE(r.has_sinusoid);
  StiffnessOptions exact;
  exact.sweep_points = 0;
  const double jt = SolveStiffness(arm, act, CostIndex::kJT, r.trajectory, exact).indices.JT;
  const double jt_sinusoid = SolveStiffness(arm, act, CostIndex::kJT, r.sinusoid, exact).indices.JT;
  EXPECT_LT(jt, jt_sinusoid);
  EXPECT_NEAR(r.summary.objective, jt, 1e-3 * jt);
  EXPECT_NEAR(r.summary.sinusoid_objective, jt_sinusoid, 1e-3 * jt_sinusoid);
  ExpectWaypointsMet(arm, r.trajectory, task);
}

}  // namespace
}  // namespace springtune
