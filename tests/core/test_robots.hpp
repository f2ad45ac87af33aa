// Spatial robots shared by the core tests of the spatial dynamics and kinematics: a UR5-class
// arm made deliberately generic, a three-joint chain with a tilted axis, random chains and
// planar arms, and forward kinematics written here from the RobotModel fields (products of
// homogeneous transforms) that shares no code with core/src/kinematics.cpp.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"

namespace springtune::testing {

inline constexpr double kRobotsPi = 3.14159265358979323846;

// URDF's rpy: R = Rz(yaw) Ry(pitch) Rx(roll).
inline Eigen::Matrix3d Rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A physical (positive definite, triangle-inequality) inertia about the COM with principal
// axes `axes`: from the second moments s of the mass distribution, I = m (s_y + s_z, ...).
inline Eigen::Matrix3d BodyInertia(double mass, const Eigen::Vector3d& s,
                                   const Eigen::Matrix3d& axes) {
  const Eigen::Vector3d principal(s.y() + s.z(), s.x() + s.z(), s.x() + s.y());
  return axes * (mass * principal).asDiagonal() * axes.transpose();
}

inline RobotBody MakeBody(const std::string& name, const Eigen::Matrix3d& rotation,
                          const Eigen::Vector3d& translation, const Eigen::Vector3d& axis,
                          double mass, const Eigen::Vector3d& com,
                          const Eigen::Vector3d& second_moments,
                          const Eigen::Matrix3d& inertia_axes, double damping) {
  RobotBody b;
  b.joint_name = name;
  b.rotation = rotation;
  b.translation = translation;
  b.axis = axis.normalized();
  b.mass = mass;
  b.com = com;
  b.inertia = BodyInertia(mass, second_moments, inertia_axes);
  b.damping = damping;
  return b;
}

// A UR5-class arm (the UR5 URDF's origins and masses) made deliberately generic: every origin
// slightly rotated, two axes off the body axes, COMs off the link axes, full inertias.
inline RobotModel Ur5Like() {
  RobotModel r;
  r.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  r.bodies = {
      MakeBody("shoulder_pan_joint", Rpy(0.02, -0.03, 0.05), {0.0, 0.0, 0.089159},
               Eigen::Vector3d::UnitZ(), 3.7, {0.004, -0.012, 0.01}, {0.0030, 0.0025, 0.0020},
               Rpy(0.3, 0.1, -0.4), 0.30),
      MakeBody("shoulder_lift_joint", Rpy(0.01, kRobotsPi / 2 + 0.02, -0.015), {0.0, 0.13585, 0.0},
               {0.05, 1.0, -0.03}, 8.393, {0.01, -0.02, 0.28}, {0.0018, 0.0021, 0.025},
               Rpy(0.3, -0.2, 0.5), 0.50),
      MakeBody("elbow_joint", Rpy(-0.04, 0.03, 0.02), {0.0, -0.1197, 0.425},
               Eigen::Vector3d::UnitY(), 2.275, {-0.008, 0.015, 0.25}, {0.0009, 0.0011, 0.018},
               Rpy(-0.2, 0.15, 0.35), 0.20),
      MakeBody("wrist_1_joint", Rpy(0.03, kRobotsPi / 2 - 0.01, 0.04), {0.0, 0.0, 0.39225},
               {-0.04, 1.0, 0.06}, 1.219, {0.002, 0.01, 0.005}, {0.0011, 0.0013, 0.0009},
               Rpy(0.5, 0.4, -0.3), 0.05),
      MakeBody("wrist_2_joint", Rpy(-0.02, 0.01, 0.03), {0.0, 0.093, 0.0}, Eigen::Vector3d::UnitZ(),
               1.219, {-0.003, 0.004, 0.006}, {0.0012, 0.0010, 0.0008}, Rpy(-0.6, 0.2, 0.1), 0.05),
      MakeBody("wrist_3_joint", Rpy(0.01, -0.02, 0.01), {0.0, 0.0, 0.09465},
               Eigen::Vector3d::UnitY(), 0.1879, {0.001, -0.002, 0.02}, {0.0004, 0.0003, 0.0002},
               Rpy(0.2, -0.5, 0.7), 0.02),
  };
  r.tip_translation = Eigen::Vector3d(0.0, 0.0823, 0.0);
  r.tip_rotation = Rpy(-kRobotsPi / 2, 0.0, 0.0);
  return r;
}

// Three joints, the second about a tilted axis in a rolled frame.
inline RobotModel TiltedThreeLink() {
  RobotModel r;
  r.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  r.bodies = {
      MakeBody("base_yaw", Eigen::Matrix3d::Identity(), {0.0, 0.0, 0.1}, Eigen::Vector3d::UnitZ(),
               2.0, {0.02, 0.01, 0.1}, {0.002, 0.003, 0.01}, Rpy(0.1, 0.2, 0.3), 0.1),
      MakeBody("tilted_shoulder", Rpy(0.4, 0.0, 0.0), {0.05, 0.0, 0.3}, {0.3, 0.2, 1.0}, 1.2,
               {0.12, 0.01, -0.02}, {0.01, 0.001, 0.0015}, Rpy(-0.3, 0.4, 0.2), 0.05),
      MakeBody("elbow", Rpy(0.0, 0.3, -0.2), {0.25, 0.02, 0.0}, {0.0, 1.0, 0.4}, 0.6,
               {0.09, -0.01, 0.015}, {0.006, 0.0006, 0.0008}, Rpy(0.25, -0.1, 0.6), 0.02),
  };
  r.tip_translation = Eigen::Vector3d(0.2, 0.0, 0.01);
  return r;
}

// n random bodies from a seeded RNG: random origins, unit axes, COMs, full inertias.
inline RobotModel RandomChain(int n, unsigned seed, bool damped = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.2, 1.0);
  std::normal_distribution<double> g;
  RobotModel r;
  r.gravity = Eigen::Vector3d(0.0, 0.0, -9.81);
  for (int j = 0; j < n; ++j) {
    const double mass = 0.2 + 2.8 * pos(rng);
    const Eigen::Vector3d axis(g(rng), g(rng), g(rng));
    r.bodies.push_back(MakeBody("random_joint_" + std::to_string(j + 1),
                                Rpy(kRobotsPi * u(rng), kRobotsPi * u(rng), kRobotsPi * u(rng)),
                                0.3 * Eigen::Vector3d(u(rng), u(rng), u(rng)), axis, mass,
                                0.15 * Eigen::Vector3d(u(rng), u(rng), u(rng)),
                                0.01 * Eigen::Vector3d(pos(rng), pos(rng), pos(rng)),
                                Rpy(kRobotsPi * u(rng), kRobotsPi * u(rng), kRobotsPi * u(rng)),
                                damped ? 0.3 * pos(rng) : 0.0));
  }
  r.tip_translation = 0.2 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  return r;
}

inline RobotModel Undamped(RobotModel r) {
  for (RobotBody& b : r.bodies) b.damping = 0.0;
  return r;
}

inline ArmModel RandomPlanarArm(int n, Plane plane, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmModel arm;
  arm.plane = plane;
  for (int j = 0; j < n; ++j) {
    Link l;
    l.length = 0.1 + 0.4 * u(rng);
    l.mass = 0.2 + 1.8 * u(rng);
    l.com = l.length * (1.2 * u(rng) - 0.1);  // also slightly outside the link
    l.inertia = 1e-3 + 1e-2 * u(rng);
    l.damping = 0.1 * u(rng);
    arm.links.push_back(l);
  }
  return arm;
}

// --- Independent kinematics and dynamics --------------------------------------------------------

// Rot(a, φ) = I + sin φ [a]× + (1 − cos φ) [a]×², a unit.
inline Eigen::Matrix3d AxisRotation(const Eigen::Vector3d& a, double phi) {
  Eigen::Matrix3d k;
  k << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return Eigen::Matrix3d::Identity() + std::sin(phi) * k + (1.0 - std::cos(phi)) * k * k;
}

inline Eigen::Matrix4d Homogeneous(const Eigen::Matrix3d& r, const Eigen::Vector3d& p) {
  Eigen::Matrix4d x = Eigen::Matrix4d::Identity();
  x.topLeftCorner<3, 3>() = r;
  x.topRightCorner<3, 1>() = p;
  return x;
}

inline Eigen::Vector3d Apply(const Eigen::Matrix4d& x, const Eigen::Vector3d& p) {
  return (x * p.homogeneous()).head<3>();
}

// X_root←body j = Π_i [rotation_i · Rot(axis_i, q_i) | translation_i], and the world axes.
struct OwnChain {
  std::vector<Eigen::Matrix4d> body;
  std::vector<Eigen::Vector3d> axis;
};

inline OwnChain OwnForward(const RobotModel& robot, const Eigen::VectorXd& q) {
  OwnChain c;
  Eigen::Matrix4d x = Eigen::Matrix4d::Identity();
  for (int j = 0; j < robot.dof(); ++j) {
    const RobotBody& b = robot.bodies[j];
    x = x * Homogeneous(b.rotation * AxisRotation(b.axis, q(j)), b.translation);
    c.body.push_back(x);
    c.axis.push_back(x.topLeftCorner<3, 3>() * b.axis);
  }
  return c;
}

inline Eigen::VectorXd Random(int n, double bound, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-bound, bound);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

// The largest error a test saw, in the XML report (--gtest_output=xml).
inline void Report(const std::string& key, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", value);
  ::testing::Test::RecordProperty(key, text);
}

}  // namespace springtune::testing
