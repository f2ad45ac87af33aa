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

std::string ResolveWaypoints(const RobotModel& arm, const TrajectoryTask& task,
                             std::vector<Waypoint>* out) {
  const int n = arm.dof();
  const int dims = arm.point_dimension();
  out->clear();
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
    for (std::size_t k = 0; k < out->size(); ++k) {
      const Waypoint& o = (*out)[k];
      if (std::fabs(o.time - w.time) > 1e-12 * task.period) continue;
      auto position = [&](const Waypoint& p) -> Eigen::Vector3d {
        if (p.point) return *p.point;
        return TipPosition(arm, *p.q);
      };
      const bool same = (o.q && w.q) ? (*o.q - *w.q).cwiseAbs().maxCoeff() <= 1e-12
                                     : (position(o) - position(w)).head(dims).norm() <= 1e-9;
      if (!same) {
        return at + "contradicts waypoint " + std::to_string(k + 1) + ": the same time " +
               Num(w.time) + " s with a different position";
      }
    }
    out->push_back(w);
  }
  return "";
}

}  // namespace springtune
