// The planar arm as a robot, validation and labels of the robot model (robot_model.hpp).
#include "springtune/core/robot_model.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace springtune {
namespace {

std::string Num(double v) {
  std::ostringstream s;
  s.precision(10);  // an axis of norm 1 + 1e-8 must not read "1"
  s << v;
  return s.str();
}

bool Finite(const Eigen::MatrixXd& m) { return m.allFinite(); }

}  // namespace

RobotModel::RobotModel(const ArmModel& arm) : planar(arm) {
  bodies.reserve(arm.links.size());
  for (std::size_t j = 0; j < arm.links.size(); ++j) {
    const Link& l = arm.links[j];
    RobotBody b;
    b.joint_name = "joint" + std::to_string(j + 1);
    b.translation = Eigen::Vector3d(j == 0 ? 0.0 : arm.links[j - 1].length, 0.0, 0.0);
    b.axis = Eigen::Vector3d::UnitZ();
    b.mass = l.mass;
    b.com = Eigen::Vector3d(l.com, 0.0, 0.0);
    // A rod along x: only the moment about z enters planar motion.
    b.inertia = Eigen::Vector3d(0.0, l.inertia, l.inertia).asDiagonal();
    b.damping = l.damping;
    bodies.push_back(b);
  }
  gravity = Eigen::Vector3d(0.0, -arm.gravity(), 0.0);
  if (!arm.links.empty()) tip_translation = Eigen::Vector3d(arm.links.back().length, 0.0, 0.0);
}

std::vector<std::string> RobotModel::joint_names() const {
  std::vector<std::string> names;
  names.reserve(bodies.size());
  for (const RobotBody& b : bodies) names.push_back(b.joint_name);
  return names;
}

double RobotModel::reach() const {
  double r = tip_translation.norm();
  for (std::size_t j = 1; j < bodies.size(); ++j) r += bodies[j].translation.norm();
  return r;
}

std::string JointLabel(const RobotModel& robot, int joint) {
  std::string generic = "joint " + std::to_string(joint + 1);
  if (joint < 0 || joint >= robot.dof()) return generic;
  const std::string& name = robot.bodies[joint].joint_name;
  if (name.empty() || name == "joint" + std::to_string(joint + 1)) return generic;
  return generic + " (" + name + ")";
}

void RobotModel::Validate() const {
  if (planar) {
    planar->Validate();  // the bodies were built from it
    return;
  }
  if (bodies.empty()) throw std::invalid_argument("robot: expected at least one joint, got none");
  if (!gravity.allFinite()) throw std::invalid_argument("robot: gravity must be finite");
  if (!Finite(tip_rotation) || !tip_translation.allFinite()) {
    throw std::invalid_argument("robot: the tip frame must be finite");
  }
  for (int j = 0; j < dof(); ++j) {
    const RobotBody& b = bodies[j];
    const std::string at = JointLabel(*this, j) + ": ";
    auto require = [&](bool ok, const std::string& what) {
      if (!ok) throw std::invalid_argument(at + what);
    };
    require(Finite(b.rotation) && b.translation.allFinite(), "its origin must be finite");
    require((b.rotation.transpose() * b.rotation - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
                b.rotation.determinant() > 0.0,
            "its origin's rotation must be a rotation matrix");
    require(b.axis.allFinite() && std::fabs(b.axis.norm() - 1.0) < 1e-9,
            "the axis must be a unit vector, got norm " + Num(b.axis.norm()));
    require(std::isfinite(b.mass) && b.mass >= 0.0, "mass must be >= 0, got " + Num(b.mass));
    require(b.com.allFinite(), "the centre of mass must be finite");
    require(Finite(b.inertia) &&
                (b.inertia - b.inertia.transpose()).norm() <= 1e-12 * (1.0 + b.inertia.norm()),
            "the inertia must be a finite symmetric matrix");
    const double smallest =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(b.inertia, Eigen::EigenvaluesOnly)
            .eigenvalues()
            .minCoeff();
    require(
        smallest >= -1e-12 * (1.0 + b.inertia.trace()),
        "the inertia must be positive semidefinite, its smallest eigenvalue is " + Num(smallest));
    require(std::isfinite(b.damping) && b.damping >= 0.0,
            "damping must be >= 0, got " + Num(b.damping));
    require(!std::isnan(b.lower) && !std::isnan(b.upper) && b.lower <= b.upper,
            "the lower limit must not exceed the upper one");
  }
}

}  // namespace springtune
