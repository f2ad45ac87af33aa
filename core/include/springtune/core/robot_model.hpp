// The one robot model every algorithm of springtune runs on: a spatial serial chain of
// revolute joints (Featherstone's "kinematic tree" restricted to a chain, Pinocchio's Model).
// Body j is the rigid body that joint j moves, with everything fixed to it merged in; its frame
// is joint j's frame. The planar arm of physics.md §1 is a special case built by the
// converting constructor (all axes along z, links along x), and keeps its planar description
// so that the planar Newton–Euler kernel (dynamics.hpp) and the two-link inverse kinematics
// can be used on it; the spatial kernel (rnea.hpp) gives the same τ to rounding, which a test
// holds. Plain data with a Validate() that says what is wrong; algorithms are free functions.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "springtune/core/model.hpp"

namespace springtune {

// One actuated (revolute) joint and the rigid body it carries. All vectors of the body in its
// own (joint) frame; the joint frame at q = 0 is placed in the parent body's frame by
// (rotation, translation), and the joint turns the body about `axis` by q:
//   X_parent←body(q) = [rotation · Rot(axis, q) | translation].
struct RobotBody {
  std::string joint_name;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();        // unit
  double mass = 0.0;                                      // kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          // m, in the body frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      // kg·m², about the COM, body axes
  double damping = 0.0;                                   // N·m·s/rad, viscous: b·q̇
  double lower = -kInfinity;                              // rad: position limits (URDF); ±∞:
  double upper = kInfinity;                               // none
};

struct RobotModel {
  std::vector<RobotBody> bodies;
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();  // m/s², in the root frame
  // The tip frame (Cartesian waypoints, the end effector) in the last body's frame.
  Eigen::Matrix3d tip_rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d tip_translation = Eigen::Vector3d::Zero();
  // Set when the robot is the planar arm of physics.md §1 (built from it).
  std::optional<ArmModel> planar;

  RobotModel() = default;
  // The planar arm as a spatial chain: joint j about z at the end of link j−1, the link along
  // the body's x axis, gravity along −y in a vertical plane. A planar arm *is* a robot, so the
  // conversion is implicit.
  RobotModel(const ArmModel& arm);  // NOLINT(google-explicit-constructor)

  int dof() const { return static_cast<int>(bodies.size()); }
  bool is_planar() const { return planar.has_value(); }
  // Coordinates of a Cartesian waypoint: (x, y) for the planar arm, (x, y, z) otherwise.
  int point_dimension() const { return is_planar() ? 2 : 3; }
  std::vector<std::string> joint_names() const;
  // An upper bound of the distance from joint 1's axis point to the tip: a point farther
  // than this from joint 1's origin cannot be reached.
  double reach() const;

  // Throws std::invalid_argument naming the offending joint (by name) and field.
  void Validate() const;
};

// "joint 2 (shoulder_lift_joint)" for messages; "joint 2" where the name is the generic one.
std::string JointLabel(const RobotModel& robot, int joint);

}  // namespace springtune
