// The URDF robot reader (proto/src/urdf_robot.cpp), through the task parser: the paper's
// planar arm written as URDF against the planar model, frames against a hand-computed product
// of the URDF transforms, the merging of fixed joints and of links off the chain, limits, the
// example robots of examples/robots, and every refusal with its code and path.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "springtune/core/kinematics.hpp"
#include "springtune/core/rnea.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

#ifndef SPRINGTUNE_ROBOTS_DIR
#define SPRINGTUNE_ROBOTS_DIR SPRINGTUNE_SOURCE_DIR "/examples/robots"
#endif

namespace springtune::proto {
namespace {

using nlohmann::json;
constexpr double kPi = 3.14159265358979323846;

// ---- fixtures ---------------------------------------------------------------------------

std::string Num(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string Vec(const Eigen::Vector3d& v) {
  return Num(v.x()) + " " + Num(v.y()) + " " + Num(v.z());
}

struct Inertial {
  double mass = 1.0;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  // ixx ixy ixz iyy iyz izz
  double ixx = 0.01, ixy = 0.0, ixz = 0.0, iyy = 0.01, iyz = 0.0, izz = 0.01;

  Eigen::Matrix3d Tensor() const {
    Eigen::Matrix3d I;
    I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
    return I;
  }
};

// Writes URDF text element by element.
class Urdf {
 public:
  explicit Urdf(std::string name = "test") : name_(std::move(name)) {}

  Urdf& Link(const std::string& name) { return Raw("<link name='" + name + "'/>"); }
  Urdf& Link(const std::string& name, const Inertial& in) {
    return Raw("<link name='" + name + "'><inertial><origin xyz='" + Vec(in.xyz) + "' rpy='" +
               Vec(in.rpy) + "'/><mass value='" + Num(in.mass) + "'/><inertia ixx='" + Num(in.ixx) +
               "' ixy='" + Num(in.ixy) + "' ixz='" + Num(in.ixz) + "' iyy='" + Num(in.iyy) +
               "' iyz='" + Num(in.iyz) + "' izz='" + Num(in.izz) + "'/></inertial></link>");
  }
  // A revolute joint gets <limit lower upper effort velocity> unless `extra` has a <limit>.
  Urdf& Joint(const std::string& name, const std::string& type, const std::string& parent,
              const std::string& child, const Eigen::Vector3d& xyz = Eigen::Vector3d::Zero(),
              const Eigen::Vector3d& rpy = Eigen::Vector3d::Zero(),
              const std::string& axis = "0 0 1", const std::string& extra = "") {
    std::string text = "<joint name='" + name + "' type='" + type + "'><parent link='" + parent +
                       "'/><child link='" + child + "'/><origin xyz='" + Vec(xyz) + "' rpy='" +
                       Vec(rpy) + "'/>";
    if (!axis.empty()) text += "<axis xyz='" + axis + "'/>";
    if ((type == "revolute" || type == "prismatic") && extra.find("<limit") == std::string::npos) {
      text += "<limit lower='-3' upper='3' effort='10' velocity='2'/>";
    }
    return Raw(text + extra + "</joint>");
  }
  Urdf& Raw(const std::string& element) {
    body_ += "  " + element + "\n";
    return *this;
  }
  std::string Text() const { return "<robot name='" + name_ + "'>\n" + body_ + "</robot>\n"; }

 private:
  std::string name_;
  std::string body_;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Robots(const std::string& file) {
  return ReadFile(std::string(SPRINGTUNE_ROBOTS_DIR) + "/" + file);
}

json ActuatorJoint() {
  return json::parse(R"({"motor_inertia": 0.01, "stiffness": {"min": 0.05, "max": 0.82},
      "motor": {"resistance": 3.69, "torque_constant": 0.0184, "gear_ratio": 186,
                "recovery": 0.0}})");
}

// A Fourier task of n joints on the given robot block.
json UrdfTask(const json& robot, int n) {
  json task = testing::ContractTask();
  task["robot"] = robot;
  task["actuator"]["joints"] = json::array();
  task["trajectory"]["fourier"]["joints"] = json::array();
  for (int j = 0; j < n; ++j) {
    task["actuator"]["joints"].push_back(ActuatorJoint());
    task["trajectory"]["fourier"]["joints"].push_back(
        {{"offset", 0.3 * j - 0.2}, {"cos", {0.4 + 0.1 * j}}, {"sin", {0.2}}});
  }
  return task;
}

json UrdfTask(const std::string& urdf, int n) { return UrdfTask(json{{"urdf", urdf}}, n); }

RobotModel ParseRobotOf(const json& task) {
  const ParsedTask parsed = ParseTaskJson(task);
  if (!parsed.ok()) {
    ADD_FAILURE() << parsed.error->code << " " << parsed.error->path << ": "
                  << parsed.error->message;
    return {};
  }
  return parsed.task->robot;
}

Eigen::VectorXd Tau(const RobotModel& robot, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                    const Eigen::VectorXd& ddq) {
  DynamicsData<double> data(robot);
  Eigen::VectorXd tau(robot.dof());
  InverseDynamics(robot, data, q.data(), dq.data(), ddq.data(), tau.data());
  return tau;
}

// τ of the two models agree to `tol` relative at random states.
void ExpectSameDynamics(const RobotModel& a, const RobotModel& b, double tol, int trials = 20) {
  ASSERT_EQ(a.dof(), b.dof());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int t = 0; t < trials; ++t) {
    Eigen::VectorXd q(a.dof()), dq(a.dof()), ddq(a.dof());
    for (int j = 0; j < a.dof(); ++j) {
      q(j) = u(rng);
      dq(j) = u(rng);
      ddq(j) = u(rng);
    }
    const Eigen::VectorXd ta = Tau(a, q, dq, ddq), tb = Tau(b, q, dq, ddq);
    EXPECT_LE((ta - tb).norm(), tol * std::max(1e-300, tb.norm()))
        << ta.transpose() << " vs " << tb.transpose();
  }
}

Eigen::Vector3d Z() { return Eigen::Vector3d::Zero(); }

Eigen::Matrix3d Rpy(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

Eigen::Isometry3d Origin(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Rpy(rpy);
  t.translation() = xyz;
  return t;
}

Eigen::Isometry3d Turn(const Eigen::Vector3d& axis, double q) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(q, axis.normalized()).toRotationMatrix();
  return t;
}

// ---- 1. the paper's planar arm ------------------------------------------------------------

TEST(UrdfRobotTest, PaperArmMatchesThePlanarModel) {
  for (const char* plane : {"horizontal", "vertical"}) {
    SCOPED_TRACE(plane);
    json planar_task = testing::ContractTask();
    planar_task["robot"]["plane"] = plane;
    const json gravity = std::string(plane) == "vertical" ? json{0, -9.81, 0} : json{0, 0, 0};
    json urdf_task = planar_task;
    urdf_task["robot"] = {{"urdf", Robots("paper_two_link.urdf")}, {"gravity", gravity}};

    const ParsedTask planar = ParseTaskJson(planar_task);
    const ParsedTask spatial = ParseTaskJson(urdf_task);
    ASSERT_TRUE(planar.ok()) << planar.error->message;
    ASSERT_TRUE(spatial.ok()) << spatial.error->message;
    const RobotModel& a = planar.task->robot;
    const RobotModel& b = spatial.task->robot;
    ASSERT_TRUE(a.is_planar());
    ASSERT_FALSE(b.is_planar());
    EXPECT_EQ(b.joint_names(), (std::vector<std::string>{"joint1", "joint2"}));
    EXPECT_TRUE(b.tip_translation.isApprox(Eigen::Vector3d(0.1, 0, 0)));
    ExpectSameDynamics(b, a, 1e-12);
    for (const RobotBody& body : b.bodies) {  // continuous: no limits
      EXPECT_EQ(body.lower, -kInfinity);
      EXPECT_EQ(body.upper, kInfinity);
      EXPECT_DOUBLE_EQ(body.damping, 0.01);
    }

    const StiffnessSolution sa =
        SolveStiffness(a, planar.task->actuation, planar.task->index, planar.task->trajectory,
                       planar.task->stiffness_options);
    const StiffnessSolution sb =
        SolveStiffness(b, spatial.task->actuation, spatial.task->index, spatial.task->trajectory,
                       spatial.task->stiffness_options);
    ASSERT_EQ(sa.springs.size(), 2u);
    ASSERT_EQ(sb.springs.size(), 2u);
    for (int j = 0; j < 2; ++j) {
      EXPECT_NEAR(sb.springs[j].stiffness, sa.springs[j].stiffness,
                  1e-12 * std::fabs(sa.springs[j].stiffness));
    }
    EXPECT_NEAR(sb.savings_vs_rigid, sa.savings_vs_rigid, 1e-12);
  }
}

// ---- 2. frames --------------------------------------------------------------------------

TEST(UrdfRobotTest, TipIsTheProductOfTheUrdfTransforms) {
  const Eigen::Vector3d o1(0.02, -0.01, 0.1), r1(0.1, -0.2, 0.3);
  const Eigen::Vector3d o2(0.05, 0.1, 0.2), r2(-0.4, 0.25, 1.1);
  const Eigen::Vector3d o3(0.0, -0.03, 0.25), r3(0.7, 0.1, -0.5);
  const Eigen::Vector3d ot(0.01, 0.02, 0.12), rt(0.3, -0.6, 0.9);
  const Eigen::Vector3d a1(0, 0, 1), a2(0.3, 1.0, -0.2), a3(1.0, 2.0, 3.0);
  const std::string text = Urdf()
                               .Link("base")
                               .Link("l1", Inertial{})
                               .Link("l2", Inertial{})
                               .Link("l3", Inertial{})
                               .Link("tool")
                               .Joint("j1", "revolute", "base", "l1", o1, r1, Vec(a1))
                               .Joint("j2", "continuous", "l1", "l2", o2, r2, Vec(a2))
                               .Joint("j3", "revolute", "l2", "l3", o3, r3, Vec(a3))
                               .Joint("tool_joint", "fixed", "l3", "tool", ot, rt, "")
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 3));
  ASSERT_EQ(robot.dof(), 3);
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"j1", "j2", "j3"}));
  EXPECT_TRUE(robot.bodies[1].axis.isApprox(a2.normalized(), 1e-15));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int t = 0; t < 10; ++t) {
    const Eigen::Vector3d q(u(rng), u(rng), u(rng));
    const Eigen::Isometry3d expected = Origin(o1, r1) * Turn(a1, q(0)) * Origin(o2, r2) *
                                       Turn(a2, q(1)) * Origin(o3, r3) * Turn(a3, q(2)) *
                                       Origin(ot, rt);
    const ChainPoses poses = ForwardPoses(robot, q);
    EXPECT_LE((TipPosition(robot, q) - expected.translation()).norm(), 1e-14);
    EXPECT_LE((poses.tip_rotation - expected.linear()).norm(), 1e-14);
  }
}

TEST(UrdfRobotTest, InertialFrameRotatesTheTensorIntoTheLink) {
  Inertial in;
  in.mass = 0.7;
  in.xyz = Eigen::Vector3d(0.1, 0.02, -0.03);
  in.rpy = Eigen::Vector3d(0.4, -0.3, 1.2);
  in.ixx = 0.03, in.iyy = 0.02, in.izz = 0.015, in.ixy = 0.001, in.ixz = -0.002, in.iyz = 0.0005;
  const std::string text =
      Urdf().Link("base").Link("l1", in).Joint("j1", "continuous", "base", "l1").Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 1));
  ASSERT_EQ(robot.dof(), 1);
  const Eigen::Matrix3d R = Rpy(in.rpy);
  EXPECT_DOUBLE_EQ(robot.bodies[0].mass, 0.7);
  EXPECT_LE((robot.bodies[0].com - in.xyz).norm(), 1e-15);
  EXPECT_LE((robot.bodies[0].inertia - R * in.Tensor() * R.transpose()).norm(), 1e-15);
}

TEST(UrdfRobotTest, MissingAxisIsX) {
  const std::string text = Urdf()
                               .Link("base")
                               .Link("l1", Inertial{})
                               .Joint("j1", "continuous", "base", "l1", Z(), Z(), "")
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 1));
  ASSERT_EQ(robot.dof(), 1);
  EXPECT_EQ(robot.bodies[0].axis, Eigen::Vector3d::UnitX());
  EXPECT_EQ(robot.gravity, Eigen::Vector3d(0, 0, -9.81));  // the default
}

// ---- 3. merging, tips, limits -----------------------------------------------------------

// The mass properties of inertials placed at `frames` in one body: mass, COM, inertia about it.
RobotBody Merge(const std::vector<std::pair<Inertial, Eigen::Isometry3d>>& parts) {
  RobotBody b;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  for (const auto& [in, frame] : parts) {
    b.mass += in.mass;
    first += in.mass * (frame * in.xyz);
  }
  b.com = first / b.mass;
  for (const auto& [in, frame] : parts) {
    const Eigen::Matrix3d R = frame.linear() * Rpy(in.rpy);
    const Eigen::Vector3d d = frame * in.xyz - b.com;
    b.inertia += R * in.Tensor() * R.transpose() +
                 in.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  return b;
}

Inertial SomeInertial(double mass, double x) {
  Inertial in;
  in.mass = mass;
  in.xyz = Eigen::Vector3d(x, 0.01, -0.02);
  in.rpy = Eigen::Vector3d(0.2, 0.3, -0.1);
  in.ixx = 0.004, in.iyy = 0.003, in.izz = 0.002, in.ixy = 0.0002;
  return in;
}

TEST(UrdfRobotTest, FixedJointInsideTheChainIsMerged) {
  const Inertial m1 = SomeInertial(0.8, 0.1), m2 = SomeInertial(0.5, 0.05);
  const Inertial m3 = SomeInertial(0.4, 0.12), m0 = SomeInertial(3.0, 0.0);
  const Eigen::Vector3d of(0.2, 0.0, 0.05), rf(0.0, 0.5, 0.2);   // the fixed joint
  const Eigen::Vector3d o2(0.1, 0.03, 0.0), r2(0.3, 0.0, -0.4);  // j2 in l1b
  const Eigen::Vector3d ob(0.0, 0.0, 0.3), rb(0.1, 0.2, 0.3);    // base → mount (fixed)
  const std::string text = Urdf()
                               .Link("base", m0)
                               .Link("mount")
                               .Link("l1", m1)
                               .Link("l1b", m2)
                               .Link("l2", m3)
                               .Joint("base_fixed", "fixed", "base", "mount", ob, rb, "")
                               .Joint("j1", "revolute", "mount", "l1", Z(), Z(), "0 1 0")
                               .Joint("mid", "fixed", "l1", "l1b", of, rf, "")
                               .Joint("j2", "revolute", "l1b", "l2", o2, r2, "1 0 0")
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 2));
  ASSERT_EQ(robot.dof(), 2);

  RobotModel expected;
  expected.gravity = Eigen::Vector3d(0, 0, -9.81);
  RobotBody b1 = Merge({{m1, Eigen::Isometry3d::Identity()}, {m2, Origin(of, rf)}});
  b1.joint_name = "j1";
  b1.rotation = Rpy(rb);
  b1.translation = ob;
  b1.axis = Eigen::Vector3d::UnitY();
  RobotBody b2 = Merge({{m3, Eigen::Isometry3d::Identity()}});
  const Eigen::Isometry3d j2 = Origin(of, rf) * Origin(o2, r2);
  b2.rotation = j2.linear();
  b2.translation = j2.translation();
  b2.axis = Eigen::Vector3d::UnitX();
  expected.bodies = {b1, b2};
  EXPECT_LE((robot.bodies[0].inertia - b1.inertia).norm(), 1e-15);
  EXPECT_LE((robot.bodies[0].com - b1.com).norm(), 1e-15);
  EXPECT_LE((robot.bodies[1].rotation - b2.rotation).norm(), 1e-15);
  ExpectSameDynamics(robot, expected, 1e-12);
  // Nothing after the last joint: the tip is l2's frame.
  EXPECT_EQ(robot.tip_translation, Eigen::Vector3d::Zero());
}

TEST(UrdfRobotTest, TrailingFixedToolIsTheDefaultTip) {
  const Eigen::Vector3d ot(0.0, 0.05, 0.2), rt(0.0, 0.0, 1.0);
  const Inertial tool_mass = SomeInertial(0.3, 0.02), m1 = SomeInertial(1.0, 0.1);
  const std::string text = Urdf()
                               .Link("base")
                               .Link("l1", m1)
                               .Link("flange")
                               .Link("tool", tool_mass)
                               .Joint("j1", "continuous", "base", "l1")
                               .Joint("flange_joint", "fixed", "l1", "flange", ot, rt, "")
                               .Joint("tool_joint", "fixed", "flange", "tool", ot, Z(), "")
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 1));
  ASSERT_EQ(robot.dof(), 1);
  const Eigen::Isometry3d tip = Origin(ot, rt) * Origin(ot, Z());
  EXPECT_LE((robot.tip_translation - tip.translation()).norm(), 1e-15);
  EXPECT_LE((robot.tip_rotation - tip.linear()).norm(), 1e-15);
  // The tool's mass is carried by body 1.
  const RobotBody merged =
      Merge({{m1, Eigen::Isometry3d::Identity()}, {tool_mass, Origin(ot, rt) * Origin(ot, Z())}});
  EXPECT_DOUBLE_EQ(robot.bodies[0].mass, 1.3);
  EXPECT_LE((robot.bodies[0].com - merged.com).norm(), 1e-15);
  EXPECT_LE((robot.bodies[0].inertia - merged.inertia).norm(), 1e-15);

  // The tip may also be named, or be an intermediate link.
  json task = UrdfTask(json{{"urdf", text}, {"tip", "flange"}}, 1);
  const RobotModel at_flange = ParseRobotOf(task);
  EXPECT_LE((at_flange.tip_translation - ot).norm(), 1e-15);
  EXPECT_DOUBLE_EQ(at_flange.bodies[0].mass, 1.3);  // links below the tip are still carried
}

// l1 carries a side branch with a movable joint (held at q = 0) and a link below the tip.
std::string SideBranchUrdf(const Inertial& m1, const Inertial& side, const Inertial& m2,
                           const Inertial& below, const Eigen::Vector3d& os,
                           const Eigen::Vector3d& rs, const Eigen::Vector3d& o2) {
  return Urdf()
      .Link("base")
      .Link("l1", m1)
      .Link("side", side)
      .Link("l2", m2)
      .Link("below", below)
      .Joint("j1", "revolute", "base", "l1", Z(), Z(), "0 0 1")
      .Joint("side_joint", "revolute", "l1", "side", os, rs, "1 0 0")
      .Joint("j2", "revolute", "l1", "l2", o2, Z(), "0 1 0")
      .Joint("below_joint", "continuous", "l2", "below", Eigen::Vector3d(0.1, 0, 0), Z(), "0 1 0")
      .Text();
}

TEST(UrdfRobotTest, SideBranchIsCarriedAtZero) {
  const Inertial m1 = SomeInertial(1.0, 0.1), side = SomeInertial(0.4, 0.03);
  const Inertial m2 = SomeInertial(0.6, 0.1), below = SomeInertial(0.2, 0.01);
  const Eigen::Vector3d os(0.0, 0.1, 0.05), rs(0.3, 0.0, 0.0), o2(0.25, 0.0, 0.0);
  const std::string text = SideBranchUrdf(m1, side, m2, below, os, rs, o2);

  // Without tip the tree branches at l1.
  const ParsedTask branched = ParseTaskJson(UrdfTask(text, 2));
  ASSERT_FALSE(branched.ok());
  EXPECT_EQ(branched.error->path, "/robot/tip");
  EXPECT_NE(branched.error->message.find("\"l1\""), std::string::npos) << branched.error->message;

  // With tip = l2: two joints; the side link in body 1 at q = 0, "below" (movable, off the
  // path) in body 2 at q = 0.
  const RobotModel robot = ParseRobotOf(UrdfTask(json{{"urdf", text}, {"tip", "l2"}}, 2));
  ASSERT_EQ(robot.dof(), 2);
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"j1", "j2"}));
  RobotModel expected;
  expected.gravity = Eigen::Vector3d(0, 0, -9.81);
  RobotBody b1 = Merge({{m1, Eigen::Isometry3d::Identity()}, {side, Origin(os, rs)}});
  b1.axis = Eigen::Vector3d::UnitZ();
  RobotBody b2 = Merge(
      {{m2, Eigen::Isometry3d::Identity()}, {below, Origin(Eigen::Vector3d(0.1, 0, 0), Z())}});
  b2.translation = o2;
  b2.axis = Eigen::Vector3d::UnitY();
  expected.bodies = {b1, b2};
  ExpectSameDynamics(robot, expected, 1e-12);

  // Tip = below: three joints, nothing is off the path any more except the side link.
  const RobotModel longer = ParseRobotOf(UrdfTask(json{{"urdf", text}, {"tip", "below"}}, 3));
  EXPECT_EQ(longer.joint_names(), (std::vector<std::string>{"j1", "j2", "below_joint"}));
  // Root in the middle of the chain: joints above it are ignored.
  const RobotModel from_l1 =
      ParseRobotOf(UrdfTask(json{{"urdf", text}, {"root", "l1"}, {"tip", "below"}}, 2));
  EXPECT_EQ(from_l1.joint_names(), (std::vector<std::string>{"j2", "below_joint"}));
  EXPECT_LE((from_l1.bodies[0].translation - o2).norm(), 1e-15);
}

TEST(UrdfRobotTest, LinksBeforeTheFirstJointAreIgnored) {
  Inertial heavy = SomeInertial(50.0, 0.0);
  const std::string with = Urdf()
                               .Link("world")
                               .Link("base", heavy)
                               .Link("l1", SomeInertial(1.0, 0.1))
                               .Joint("world_joint", "fixed", "world", "base", {0, 0, 1}, Z(), "")
                               .Joint("j1", "continuous", "base", "l1", {0, 0, 0.1}, Z(), "0 1 0")
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(with, 1));
  ASSERT_EQ(robot.dof(), 1);
  EXPECT_DOUBLE_EQ(robot.bodies[0].mass, 1.0);
  EXPECT_LE((robot.bodies[0].translation - Eigen::Vector3d(0, 0, 1.1)).norm(), 1e-15);
}

TEST(UrdfRobotTest, LimitsAndGravity) {
  const std::string text = Urdf()
                               .Link("base")
                               .Link("l1", Inertial{})
                               .Link("l2", Inertial{})
                               .Link("l3", Inertial{})
                               .Joint("j1", "revolute", "base", "l1", Z(), Z(), "0 0 1",
                                      "<limit lower='-1.5' upper='2' effort='5' velocity='1'/>")
                               .Joint("j2", "revolute", "l1", "l2", {0.1, 0, 0}, Z(), "0 1 0",
                                      "<limit lower='0.7' upper='0.7' effort='5' velocity='1'/>")
                               .Joint("j3", "continuous", "l2", "l3", {0.1, 0, 0}, Z(), "0 1 0",
                                      "<limit lower='-1' upper='1' effort='5' velocity='1'/>"
                                      "<dynamics damping='0.2' friction='3'/>")
                               .Text();
  json task = UrdfTask(json{{"urdf", text}, {"gravity", {1.0, -2.0, -9.0}}}, 3);
  const RobotModel robot = ParseRobotOf(task);
  ASSERT_EQ(robot.dof(), 3);
  EXPECT_EQ(robot.bodies[0].lower, -1.5);
  EXPECT_EQ(robot.bodies[0].upper, 2.0);
  EXPECT_EQ(robot.bodies[1].lower, -kInfinity);  // lower = upper: no limit
  EXPECT_EQ(robot.bodies[1].upper, kInfinity);
  EXPECT_EQ(robot.bodies[2].lower, -kInfinity);  // continuous: no limit
  EXPECT_EQ(robot.bodies[2].upper, kInfinity);
  EXPECT_EQ(robot.bodies[2].damping, 0.2);  // friction is ignored, and the result says so
  EXPECT_EQ(robot.gravity, Eigen::Vector3d(1.0, -2.0, -9.0));
  {
    const ParsedTask parsed = ParseTaskJson(task);
    ASSERT_TRUE(parsed.ok());
    ASSERT_EQ(parsed.task->warnings.size(), 1u);
    EXPECT_NE(parsed.task->warnings[0].find("joint \"j3\""), std::string::npos);
    EXPECT_NE(parsed.task->warnings[0].find("friction"), std::string::npos);
  }

  // An optimize task takes the URDF's limits unless it gives its own.
  task["trajectory"] = json::parse(R"({"optimize": {"period": 2,
      "waypoints": [{"time": 0, "q": [0, 0.7, 0], "rest": true},
                    {"time": 1, "q": [1, 0.7, 0.5], "rest": true}]}})");
  ParsedTask parsed = ParseTaskJson(task);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  const auto& limits = parsed.task->optimize_task.joint_limits;
  ASSERT_EQ(limits.size(), 3u);
  EXPECT_EQ(limits[0].min, -1.5);
  EXPECT_EQ(limits[0].max, 2.0);
  EXPECT_EQ(limits[1].min, -kInfinity);
  EXPECT_EQ(limits[2].max, kInfinity);
  task["trajectory"]["optimize"]["joint_limits"] =
      json::parse(R"([{"min": -3, "max": 3}, {"min": -3, "max": 3}, {"min": -2, "max": 2}])");
  parsed = ParseTaskJson(task);
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  EXPECT_EQ(parsed.task->optimize_task.joint_limits[0].min, -3.0);
  EXPECT_EQ(parsed.task->optimize_task.joint_limits[2].max, 2.0);
}

TEST(UrdfRobotTest, XmlDeclarationAndZeroInertiaDummiesAreFine) {
  Inertial dummy;
  dummy.mass = 0.0;
  dummy.ixx = dummy.iyy = dummy.izz = 0.0;
  const std::string text = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<!-- c -->\n" +
                           Urdf()
                               .Link("base")
                               .Link("l1", dummy)
                               .Link("l2", SomeInertial(1.0, 0.1))
                               .Joint("j1", "continuous", "base", "l1")
                               .Joint("j2", "continuous", "l1", "l2", {0.1, 0, 0})
                               .Text();
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 2));
  ASSERT_EQ(robot.dof(), 2);
  EXPECT_EQ(robot.bodies[0].mass, 0.0);
}

// What real URDFs carry besides kinematics and inertia is ignored: visuals, collisions,
// materials, transmissions (whose <joint> children are not joints), gazebo extensions,
// safety controllers and calibration.
TEST(UrdfRobotTest, RealWorldElementsAreIgnored) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="arm">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base_link">
    <visual><geometry><mesh filename="package://arm/meshes/base.dae"/></geometry>
      <material name="grey"/></visual>
    <collision><geometry><cylinder radius="0.06" length="0.05"/></geometry></collision>
  </link>
  <link name="l1">
    <visual><origin xyz="0 0 0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry></visual>
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/>
    <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/>
    <calibration rising="0.0"/>
  </joint>
  <transmission name="t1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="j1"><hardwareInterface>PositionJointInterface</hardwareInterface></joint>
    <actuator name="m1"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="l1"><material>Gazebo/Grey</material></gazebo>
</robot>)";
  const RobotModel robot = ParseRobotOf(UrdfTask(text, 1));
  EXPECT_EQ(robot.joint_names(), (std::vector<std::string>{"j1"}));
}

// ---- the example robots -------------------------------------------------------------------

void ExpectPositiveDefiniteMassMatrices(const RobotModel& robot) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int t = 0; t < 20; ++t) {
    Eigen::VectorXd q(robot.dof());
    for (int j = 0; j < robot.dof(); ++j) q(j) = u(rng);
    const Eigen::MatrixXd M = MassMatrix(robot, q);
    EXPECT_LE((M - M.transpose()).norm(), 1e-12 * M.norm());
    const Eigen::VectorXd lambda = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M).eigenvalues();
    EXPECT_GT(lambda.minCoeff(), 0.0) << "q = " << q.transpose();
  }
}

TEST(UrdfRobotTest, ExampleRobots) {
  struct Example {
    const char* file;
    std::vector<std::string> joints;
  };
  const std::vector<Example> examples = {
      {"paper_two_link.urdf", {"joint1", "joint2"}},
      {"three_dof_spatial.urdf", {"base_yaw", "shoulder_pitch", "elbow"}},
      {"ur5.urdf",
       {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint",
        "wrist_2_joint", "wrist_3_joint"}}};
  for (const Example& e : examples) {
    SCOPED_TRACE(e.file);
    const RobotModel robot =
        ParseRobotOf(UrdfTask(Robots(e.file), static_cast<int>(e.joints.size())));
    EXPECT_EQ(robot.joint_names(), e.joints);
    if (robot.dof() != static_cast<int>(e.joints.size())) continue;
    ExpectPositiveDefiniteMassMatrices(robot);
  }
}

TEST(UrdfRobotTest, Ur5MatchesUniversalRobotsDh) {
  const RobotModel robot = ParseRobotOf(UrdfTask(Robots("ur5.urdf"), 6));
  ASSERT_EQ(robot.dof(), 6);
  const double d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915, d5 = 0.09465, d6 = 0.0823;
  // q = 0: the arm stretched horizontally along +x of base_link, the wrist offsets along +y.
  const Eigen::Vector3d tip0 = TipPosition(robot, Eigen::VectorXd::Zero(6));
  EXPECT_LE((tip0 - Eigen::Vector3d(-a2 - a3, d4 + d6, d1 - d5)).norm(), 1e-12) << tip0.transpose();
  // Universal Robots' DH parameters (standard DH: Rz(θ) Tz(d) Tx(a) Rx(α)); ur_description's
  // base_link is UR's DH base turned by π about z, with the same joint angles.
  auto dh = [](double theta, double d, double a, double alpha) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = (Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()) *
                  Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()))
                     .toRotationMatrix();
    t.translation() = Eigen::Vector3d(a * std::cos(theta), a * std::sin(theta), d);
    return t;
  };
  const Eigen::Matrix3d yaw_pi =
      Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (int t = 0; t < 10; ++t) {
    Eigen::VectorXd q(6);
    for (int j = 0; j < 6; ++j) q(j) = u(rng);
    const Eigen::Isometry3d T = dh(q(0), d1, 0, kPi / 2) * dh(q(1), 0, a2, 0) * dh(q(2), 0, a3, 0) *
                                dh(q(3), d4, 0, kPi / 2) * dh(q(4), d5, 0, -kPi / 2) *
                                dh(q(5), d6, 0, 0);
    EXPECT_LE((TipPosition(robot, q) - yaw_pi * T.translation()).norm(), 1e-12)
        << "q = " << q.transpose();
  }
}

// ---- 4. refusals --------------------------------------------------------------------------

struct InvalidCase {
  const char* name;
  std::function<json()> task;
  const char* code;
  const char* path;
  const char* says;  // a piece of the message
};

std::ostream& operator<<(std::ostream& os, const InvalidCase& c) { return os << c.name; }

// A two-joint arm with one edit: the joint or link strings are spliced in.
std::string TwoJoint(const std::string& j2_type = "revolute", const std::string& j2_extra = "",
                     const std::string& j2_axis = "0 1 0", const std::string& l2 = "") {
  Urdf u;
  u.Link("base").Link("l1", SomeInertial(1.0, 0.1));
  if (l2.empty()) {
    u.Link("l2", SomeInertial(0.5, 0.1));
  } else {
    u.Raw(l2);
  }
  u.Joint("j1", "revolute", "base", "l1")
      .Joint("j2", j2_type, "l1", "l2", {0.2, 0, 0}, Z(), j2_axis, j2_extra);
  return u.Text();
}

std::function<json()> Doc(std::function<std::string()> urdf, int n = 2) {
  return [urdf, n] { return UrdfTask(urdf(), n); };
}
std::function<json()> Doc(const std::string& urdf, int n = 2) {
  return [urdf, n] { return UrdfTask(urdf, n); };
}
std::function<json()> Robot(json robot, int n = 2) {
  return [robot, n] { return UrdfTask(robot, n); };
}
json WithUrdf(json extra, const std::string& urdf = TwoJoint()) {
  extra["urdf"] = urdf;
  return extra;
}

std::string InertialLink(const std::string& inner) {
  return "<link name='l2'><inertial><origin xyz='0 0 0'/>" + inner + "</inertial></link>";
}

std::string Chain(int joints) {
  Urdf u;
  u.Link("l0");
  for (int j = 1; j <= joints; ++j) {
    u.Link("l" + std::to_string(j), SomeInertial(0.1, 0.05));
    u.Joint("j" + std::to_string(j), "continuous", "l" + std::to_string(j - 1),
            "l" + std::to_string(j), {0.1, 0, 0}, Z(), j % 2 ? "0 0 1" : "0 1 0");
  }
  return u.Text();
}

const std::vector<InvalidCase>& Cases() {
  static const std::vector<InvalidCase> cases = {
      {"MalformedXml", Doc("<robot name='a'><link name='base'></robot>"), "invalid_value",
       "/robot/urdf", "malformed XML"},
      {"NotXml", Doc("just text"), "invalid_value", "/robot/urdf", ""},
      {"NotARobot", Doc("<model name='a'/>"), "invalid_value", "/robot/urdf", "<robot>"},
      {"MissingLink",
       Doc(Urdf().Link("base").Link("l1").Joint("j1", "continuous", "base", "nowhere").Text(), 1),
       "invalid_value", "/robot/urdf", "joint \"j1\": its child link \"nowhere\" is not a <link>"},
      {"PrismaticOnPath", Doc(TwoJoint("prismatic")), "invalid_value", "/robot/urdf",
       "joint \"j2\""},
      {"FloatingOnPath", Doc(TwoJoint("floating")), "invalid_value", "/robot/urdf", "joint \"j2\""},
      {"PlanarOnPath", Doc(TwoJoint("planar")), "invalid_value", "/robot/urdf", "joint \"j2\""},
      {"UnknownTypeOffPath",
       Robot(WithUrdf({{"tip", "l2"}}, Urdf()
                                           .Link("base")
                                           .Link("l1", SomeInertial(1.0, 0.1))
                                           .Link("l2", SomeInertial(1.0, 0.1))
                                           .Link("side")
                                           .Joint("j1", "continuous", "base", "l1")
                                           .Joint("j2", "continuous", "l1", "l2")
                                           .Joint("odd", "spherical", "l1", "side")
                                           .Text())),
       "invalid_value", "/robot/urdf", "joint \"odd\": unknown joint type \"spherical\""},
      {"ZeroAxis", Doc(TwoJoint("revolute", "", "0 0 0")), "invalid_value", "/robot/urdf",
       "joint \"j2\": axis must not be zero"},
      {"RevoluteWithoutLimit", Doc(TwoJoint("revolute", "<limit lower='0' upper='1'/>")),
       "invalid_value", "/robot/urdf", "joint \"j2\": a revolute joint needs <limit effort"},
      {"NegativeMass",
       Doc(TwoJoint("revolute", "", "0 1 0",
                    InertialLink("<mass value='-1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' "
                                 "iyz='0' izz='1'/>"))),
       "invalid_value", "/robot/urdf", "link \"l2\": inertial mass must be >= 0"},
      {"NegativeDamping", Doc(TwoJoint("revolute", "<dynamics damping='-0.1'/>")), "invalid_value",
       "/robot/urdf", "joint \"j2\": dynamics damping must be >= 0"},
      // Physically absurd (issue 18): refused with the bound, as for a planar arm.
      {"AbsurdMass",
       Doc(TwoJoint("revolute", "", "0 1 0",
                    InertialLink("<mass value='1e9'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' "
                                 "iyz='0' izz='1'/>"))),
       "invalid_value", "/robot/urdf", "link \"l2\": inertial mass must be at most"},
      {"AbsurdDamping", Doc(TwoJoint("revolute", "<dynamics damping='1e100'/>")), "invalid_value",
       "/robot/urdf", "joint \"j2\": dynamics damping must be at most"},
      {"NotPsdInertia",
       Doc(TwoJoint("revolute", "", "0 1 0",
                    InertialLink("<mass value='1'/><inertia ixx='1' ixy='2' ixz='0' iyy='1' "
                                 "iyz='0' izz='1'/>"))),
       "invalid_value", "/robot/urdf", "link \"l2\": inertial inertia must be positive"},
      {"TriangleInequality",
       Doc(TwoJoint("revolute", "", "0 1 0",
                    InertialLink("<mass value='1'/><inertia ixx='0.1' ixy='0' ixz='0' "
                                 "iyy='0.1' iyz='0' izz='0.3'/>"))),
       "invalid_value", "/robot/urdf", "link \"l2\": inertial inertia violates the triangle"},
      {"InertialWithoutMass",
       Doc(TwoJoint("revolute", "", "0 1 0",
                    InertialLink("<inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/>"))),
       "invalid_value", "/robot/urdf", "link \"l2\": inertial has no <mass>"},
      {"InertialWithoutInertia",
       Doc(TwoJoint("revolute", "", "0 1 0", InertialLink("<mass value='1'/>"))), "invalid_value",
       "/robot/urdf", "link \"l2\": inertial has no <inertia"},
      {"BadNumberInUrdf", Doc(TwoJoint("revolute", "<dynamics damping='abc'/>")), "invalid_value",
       "/robot/urdf", "urdfdom"},
      {"MimicOnPath", Doc(TwoJoint("revolute", "<mimic joint='j1' multiplier='1' offset='0'/>")),
       "invalid_value", "/robot/urdf", "joint \"j2\" on the chain mimics"},
      {"XacroElement",
       Doc("<robot name='a' xmlns:xacro='http://www.ros.org/wiki/xacro'><xacro:property "
           "name='l' value='1'/><link name='base'/></robot>"),
       "invalid_value", "/robot/urdf", "xacro"},
      {"XacroWithoutNamespace",
       Doc("<robot name='a'><link name='base'/><xacro:macro name='m'/></robot>"), "invalid_value",
       "/robot/urdf", "xacro:macro"},
      {"TooManyJoints", Doc(Chain(17), 17), "too_large", "/robot/urdf", "at most 16"},
      {"JointCountMismatch", Doc(TwoJoint(), 3), "mismatch", "/actuator/joints", ""},
      {"UnknownRoot", Robot(WithUrdf({{"root", "bse"}})), "invalid_value", "/robot/root",
       "\"base\""},
      {"RootNotAString", Robot(WithUrdf({{"root", 3}})), "type_error", "/robot/root", ""},
      {"UnknownTip", Robot(WithUrdf({{"tip", "l22"}})), "invalid_value", "/robot/tip", "\"l2\""},
      {"TipNotBelowRoot", Robot(WithUrdf({{"root", "l1"}, {"tip", "base"}})), "invalid_value",
       "/robot/tip", "not below"},
      {"TipIsRoot", Robot(WithUrdf({{"root", "l1"}, {"tip", "l1"}})), "invalid_value", "/robot/tip",
       "nothing to actuate"},
      {"NothingToActuate",
       Doc(Urdf().Link("base").Link("l1").Joint("f", "fixed", "base", "l1", Z(), Z(), "").Text(),
           1),
       "invalid_value", "/robot/urdf", "nothing to actuate"},
      {"BranchWithoutTip",
       Doc(Urdf()
               .Link("base")
               .Link("l1")
               .Link("a")
               .Link("b")
               .Joint("j1", "continuous", "base", "l1")
               .Joint("ja", "continuous", "l1", "a")
               .Joint("jb", "fixed", "l1", "b", Z(), Z(), "")
               .Text(),
           1),
       "missing_field", "/robot/tip", "branches"},
      {"GravityTooShort", Robot(WithUrdf({{"gravity", {0, -9.81}}})), "invalid_value",
       "/robot/gravity", ""},
      {"GravityNotNumber", Robot(WithUrdf({{"gravity", {0, "a", 0}}})), "type_error",
       "/robot/gravity/1", ""},
      {"GravityNotArray", Robot(WithUrdf({{"gravity", 9.81}})), "type_error", "/robot/gravity", ""},
      {"UrdfFileRefused", Robot(json{{"urdf_file", "robots/ur5.urdf"}}), "invalid_value",
       "/robot/urdf_file", "inline"},
      {"UnknownMember", Robot(WithUrdf({{"tipp", "l2"}})), "unknown_field", "/robot/tipp", ""},
      {"PlanarMemberMixedIn", Robot(WithUrdf({{"plane", "vertical"}})), "unknown_field",
       "/robot/plane", ""},
      {"UrdfNotAString", Robot(json{{"urdf", 3}}), "type_error", "/robot/urdf", ""},
      {"UrdfTooLarge",
       Doc([] { return "<robot name='a'>" + std::string(std::size_t{1} << 20, ' ') + "</robot>"; }),
       "too_large", "/robot/urdf", ""},
      {"DeeplyNested", Doc([] {
         std::string text = "<robot name='a'>";
         for (int k = 0; k < 200000; ++k) text += "<a>";
         return text;
       }),
       "invalid_value", "/robot/urdf", "nest deeper"},
      {"LowerAboveUpper",
       Doc(TwoJoint("revolute", "<limit lower='1' upper='-1' effort='1' velocity='1'/>")),
       "invalid_value", "/robot/urdf", "joint \"j2\": limit lower must not exceed upper"},
  };
  return cases;
}

class UrdfInvalidTest : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(UrdfInvalidTest, IsRefusedWithCodeAndPath) {
  const InvalidCase& c = GetParam();
  const ParsedTask parsed = ParseTaskJson(c.task());
  ASSERT_FALSE(parsed.ok());
  if (std::getenv("SPRINGTUNE_TEST_VERBOSE") != nullptr) {
    std::cout << c.name << ": " << parsed.error->code << " " << parsed.error->message << "\n";
  }
  EXPECT_EQ(parsed.error->code, c.code) << parsed.error->message;
  EXPECT_EQ(parsed.error->path, c.path) << parsed.error->message;
  EXPECT_NE(parsed.error->message.find(c.says), std::string::npos) << parsed.error->message;
  EXPECT_EQ(parsed.error->message.rfind(c.path, 0), 0u) << parsed.error->message;
}

INSTANTIATE_TEST_SUITE_P(Cases, UrdfInvalidTest, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(UrdfRobotTest, ParseTaskTextWorksToo) {
  const ParsedTask parsed = ParseTask(UrdfTask(TwoJoint(), 2).dump());
  ASSERT_TRUE(parsed.ok()) << parsed.error->message;
  EXPECT_EQ(parsed.task->robot.dof(), 2);
}

}  // namespace
}  // namespace springtune::proto
