// Plausibility warnings (plausibility.hpp).
#include "plausibility.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "springtune/core/trajectory.hpp"

namespace springtune::proto::detail {
namespace {

std::string Number(double x) {
  std::ostringstream out;
  out.precision(4);
  out << x;
  return out.str();
}

// The largest |q_j| of a trajectory over one period, on a grid fine for its harmonics.
double LargestAngle(const FourierTrajectory& trajectory, int joint) {
  const int samples = std::max(64, 8 * (trajectory.harmonics() + 1));
  const Kinematics k = SampleKinematics(trajectory, samples);
  return k.d[0].row(joint).cwiseAbs().maxCoeff();
}

void AngleWarning(const std::string& where, double angle, std::vector<std::string>* out) {
  if (std::fabs(angle) > kMaxPlausibleAngle) {
    out->push_back(where + " reaches " + Number(angle) +
                   " rad, beyond 2π: are the angles in degrees? (angles are in rad)");
  }
}

}  // namespace

std::vector<std::string> TaskWarnings(const Task& task) {
  std::vector<std::string> out;
  const RobotModel& robot = task.robot;
  if (robot.planar) {
    for (std::size_t j = 0; j < robot.planar->links.size(); ++j) {
      const Link& link = robot.planar->links[j];
      const std::string at = "link " + std::to_string(j + 1);
      if (link.length > kMaxPlausibleLength) {
        out.push_back(at + ": length " + Number(link.length) + " m, over " +
                      Number(kMaxPlausibleLength) + " m: millimetres? (lengths are in m)");
      }
      if (link.mass > kMaxPlausibleMass) {
        out.push_back(at + ": mass " + Number(link.mass) + " kg, over " +
                      Number(kMaxPlausibleMass) + " kg: grams? (masses are in kg)");
      }
    }
  } else {
    for (int j = 0; j < robot.dof(); ++j) {
      const RobotBody& body = robot.bodies[static_cast<std::size_t>(j)];
      const std::string at = JointLabel(robot, j);
      if (body.translation.norm() > kMaxPlausibleLength) {
        out.push_back(at + ": its origin is " + Number(body.translation.norm()) +
                      " m from the parent joint, over " + Number(kMaxPlausibleLength) +
                      " m: millimetres? (URDF lengths are in m)");
      }
      if (body.mass > kMaxPlausibleMass) {
        out.push_back(at + ": its link weighs " + Number(body.mass) + " kg, over " +
                      Number(kMaxPlausibleMass) + " kg: grams? (URDF masses are in kg)");
      }
    }
  }
  if (task.kind != Task::Kind::kOptimize) {
    for (int j = 0; j < task.trajectory.dof(); ++j) {
      AngleWarning("the trajectory of " + JointLabel(robot, j), LargestAngle(task.trajectory, j),
                   &out);
    }
  } else {
    const auto& waypoints = task.optimize_task.waypoints;
    for (std::size_t i = 0; i < waypoints.size(); ++i) {
      if (!waypoints[i].q) continue;
      for (Eigen::Index j = 0; j < waypoints[i].q->size(); ++j) {
        AngleWarning(
            "waypoint " + std::to_string(i + 1) + ", " + JointLabel(robot, static_cast<int>(j)),
            (*waypoints[i].q)(j), &out);
      }
    }
  }
  return out;
}

std::vector<std::string> SolutionWarnings(const Task& task, const StiffnessSolution& solution,
                                          const TrajectorySamples& samples) {
  std::vector<std::string> out;
  for (std::size_t j = 0; j < solution.springs.size() && j < task.actuation.joints.size(); ++j) {
    const double k = solution.springs[j].stiffness;
    const JointActuator& a = task.actuation.joints[j];
    const std::string at = JointLabel(task.robot, static_cast<int>(j));
    const bool on_min = std::isfinite(a.k_min) && a.k_min > 0.0 && k <= a.k_min * (1.0 + 1e-9);
    const bool on_max = std::isfinite(a.k_max) && a.k_max > a.k_min && k >= a.k_max * (1.0 - 1e-9);
    if (on_min || on_max) {
      out.push_back(at + ": the optimal stiffness " + Number(k) + " N·m/rad is on its " +
                    (on_min ? "lower" : "upper") + " bound: a wider stiffness range may save more");
    }
  }
  if (!task.robot.is_planar()) {
    for (int j = 0; j < task.robot.dof() && j < samples.q.rows(); ++j) {
      const RobotBody& body = task.robot.bodies[static_cast<std::size_t>(j)];
      const double low = samples.q.row(j).minCoeff();
      const double high = samples.q.row(j).maxCoeff();
      if (high > body.upper + 1e-9 || low < body.lower - 1e-9) {
        out.push_back(JointLabel(task.robot, j) + ": the trajectory spans [" + Number(low) + ", " +
                      Number(high) + "] rad, outside the URDF's limits [" + Number(body.lower) +
                      ", " + Number(body.upper) + "] rad");
      }
    }
  }
  return out;
}

}  // namespace springtune::proto::detail
