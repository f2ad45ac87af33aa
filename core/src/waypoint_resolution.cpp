// The task's waypoints resolved for the optimiser (ResolveWaypoints, trajectory_optimizer.hpp):
// checked against the period, the arm's reach and the joint limits, the planar two-link
// Cartesian ones turned into joint angles, and waypoints at the same time compared.
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "springtune/core/kinematics.hpp"
#include "springtune/core/trajectory_optimizer.hpp"

namespace springtune {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

bool SameWaypointTime(double a, double b, double period) {
  return std::fabs(a - b) <= kSameWaypointTime * period;
}

WaypointConflict FindWaypointConflict(const RobotModel& arm, double period, const Waypoint& a,
                                      const Waypoint& b) {
  if (!SameWaypointTime(a.time, b.time, period)) return WaypointConflict::kNone;
  const int dims = arm.point_dimension();
  const bool two_link = arm.is_planar() && arm.dof() == 2;
  if (a.q && b.q) {
    return (*a.q - *b.q).cwiseAbs().maxCoeff() <= kSameWaypointPosition
               ? WaypointConflict::kNone
               : WaypointConflict::kJointAngles;
  }
  if (a.point && b.point) {
    if ((*a.point - *b.point).head(dims).norm() > kSameWaypointPosition) {
      return WaypointConflict::kPoints;
    }
    return two_link && a.elbow != b.elbow ? WaypointConflict::kElbow : WaypointConflict::kNone;
  }
  const Waypoint& joint = a.q ? a : b;
  const Waypoint& cartesian = a.q ? b : a;
  if ((TipPosition(arm, *joint.q) - *cartesian.point).head(dims).norm() > kSameWaypointPosition) {
    return WaypointConflict::kJointsAndPoint;
  }
  if (two_link) {
    // The branch of q: InverseKinematics2 puts "up" on sin q2 < 0 for points with x >= 0 and
    // on sin q2 > 0 for the others. Stretched or folded (sin q2 ~ 0), the branches meet.
    const double s2 = std::sin((*joint.q)(1));
    const bool up = (s2 < 0.0) == ((*cartesian.point)(0) >= 0.0);
    if (std::fabs(s2) > kSameWaypointPosition && up != (cartesian.elbow == Elbow::kUp)) {
      return WaypointConflict::kJointsOnOtherBranch;
    }
  }
  return WaypointConflict::kNone;
}

std::string ResolveWaypoints(const RobotModel& arm, const TrajectoryTask& task,
                             std::vector<Waypoint>* out) {
  const int n = arm.dof();
  const int dims = arm.point_dimension();
  out->clear();
  std::vector<std::size_t> source;  // the task's index of each waypoint in *out
  const double reach = arm.reach();
  // The tip's distance is measured from joint 1's origin, which does not move.
  const Eigen::Vector3d base = ForwardPoses(arm, Eigen::VectorXd::Zero(n)).origin[0];
  auto point_text = [&](const Eigen::Vector3d& p) {
    std::string t = "(" + Num(p.x()) + ", " + Num(p.y());
    if (dims == 3) t += ", " + Num(p.z());
    return t + ") m";
  };
  for (std::size_t i = 0; i < task.waypoints.size(); ++i) {
    const std::string at = "waypoint " + std::to_string(i + 1) + ": ";
    Waypoint w = task.waypoints[i];
    if (!(w.time >= 0.0 && w.time < task.period)) {
      return at + "time " + Num(w.time) + " s is outside one period [0, " + Num(task.period) + ")";
    }
    if (w.q.has_value() == w.point.has_value()) return at + "give exactly one of q and point";
    if (w.q && w.q->size() != n) {
      return at + "q has " + std::to_string(w.q->size()) + " values, the arm " + std::to_string(n) +
             " joints";
    }
    if (w.point) {
      if (!w.point->allFinite()) return at + "the point must be finite";
      if (dims == 2) (*w.point)(2) = 0.0;
      const double r = (*w.point - base).head(dims).norm();
      if (arm.is_planar() && n == 1) return at + "a single joint has no inverse kinematics; give q";
      if (!arm.is_planar() && n < 3) {
        return at + "a spatial robot with fewer than 3 joints cannot be placed at a point in " +
               "general; give q";
      }
      if (arm.is_planar() && n == 2) {
        std::array<double, 2> q;
        if (!InverseKinematics2(*arm.planar, {(*w.point)(0), (*w.point)(1)}, w.elbow, &q)) {
          const ArmModel& planar = *arm.planar;
          const double lo = std::fabs(planar.links[0].length - planar.links[1].length);
          return at + "the point " + point_text(*w.point) + " is out of reach: its distance " +
                 Num(r) + " m is outside the arm's annulus [" + Num(lo) + ", " + Num(reach) + "] m";
        }
        // The angle representative: the principal value that inverse kinematics gives (the
        // elbow then moves through the stretched arm, not through the folded one), shifted by
        // 2π only where the joint limits exclude it.
        for (int j = 0; j < 2; ++j) {
          if (j >= static_cast<int>(task.joint_limits.size())) continue;
          const JointLimit& l = task.joint_limits[j];
          for (int k : {0, 1, -1, 2, -2}) {
            const double v = q[j] + k * kTwoPi;
            if (v >= l.min && v <= l.max) {
              q[j] = v;
              break;
            }
          }
        }
        w.q = Eigen::Vector2d(q[0], q[1]);
        w.point.reset();
      } else if (r > reach * (1.0 + 1e-12)) {
        return at + "the point " + point_text(*w.point) + " is out of reach: its distance " +
               Num(r) + " m from joint 1 exceeds the arm's reach " + Num(reach) + " m";
      }
    }
    if (w.q && !task.joint_limits.empty()) {
      for (int j = 0; j < n; ++j) {
        const JointLimit& l = task.joint_limits[j];
        if ((*w.q)(j) < l.min || (*w.q)(j) > l.max) {
          return at + JointLabel(arm, j) + " at " + Num((*w.q)(j)) +
                 " rad is outside its limits [" + Num(l.min) + ", " + Num(l.max) +
                 "]: every trajectory through it violates them";
        }
      }
    }
    // The check on the waypoints as written, as the parser does; a waypoint that asks for the
    // same configuration as an earlier one is merged into it (its rest kept, a joint waypoint
    // preferred): its equalities, rounded differently, would contradict each other's.
    bool merged = false;
    for (std::size_t k = 0; k < out->size() && !merged; ++k) {
      const Waypoint& earlier = task.waypoints[source[k]];
      if (FindWaypointConflict(arm, task.period, earlier, task.waypoints[i]) !=
          WaypointConflict::kNone) {
        return at + "contradicts waypoint " + std::to_string(source[k] + 1) + ": the same time " +
               Num(w.time) + " s with a different position";
      }
      if (!SameWaypointTime(earlier.time, w.time, task.period)) continue;
      Waypoint& o = (*out)[k];
      const bool rest = o.rest || w.rest;
      if (w.q && !o.q) o = w;
      o.rest = rest;
      merged = true;
    }
    if (merged) continue;
    out->push_back(w);
    source.push_back(i);
  }
  return "";
}

}  // namespace springtune
