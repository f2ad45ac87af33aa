// The job's robot against the arm's announced model (model_check.hpp).
#include "springtune/proto/model_check.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <exception>
#include <sstream>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "springtune/core/robot_model.hpp"
#include "urdf_robot.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

std::string Number(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

bool Agree(double a, double b, double tolerance) {
  if (std::isinf(a) || std::isinf(b)) return a == b;
  return std::fabs(a - b) <= tolerance * std::max(std::fabs(a), std::fabs(b)) + 1e-12;
}

class Differences {
 public:
  explicit Differences(double tolerance) : tolerance_(tolerance) {}

  void Scalar(const std::string& field, double arm, double job) {
    if (!Agree(arm, job, tolerance_)) {
      lines_.push_back(field + ": the arm has " + Number(arm) + ", the job " + Number(job));
    }
  }
  template <typename A, typename B>
  void Vector(const std::string& field, const A& arm, const B& job) {
    const double gap = (arm - job).norm();
    if (!(gap <= tolerance_ * std::max(arm.norm(), job.norm()) + 1e-12)) {
      std::ostringstream out;
      out.precision(6);
      out << field << ": the arm has [" << arm.transpose() << "], the job [" << job.transpose()
          << "]";
      lines_.push_back(out.str());
    }
  }
  void Text(const std::string& line) { lines_.push_back(line); }
  std::vector<std::string> Take() { return std::move(lines_); }

 private:
  double tolerance_;
  std::vector<std::string> lines_;
};

// A member number of a stored document, NaN when it is missing (and then never agreeing).
double Get(const json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<double>() : std::nan("");
}

void ComparePlanar(const json& arm, const json& job, Differences* d) {
  const std::string arm_plane = arm.value("plane", "");
  const std::string job_plane = job.value("plane", "");
  if (arm_plane != job_plane) {
    d->Text("robot/plane: the arm is \"" + arm_plane + "\", the job \"" + job_plane + "\"");
  }
  const json& arm_links = arm.at("links");
  const json& job_links = job.at("links");
  if (arm_links.size() != job_links.size()) {
    d->Text("robot/links: the arm has " + std::to_string(arm_links.size()) + " links, the job " +
            std::to_string(job_links.size()));
    return;
  }
  for (std::size_t j = 0; j < arm_links.size(); ++j) {
    for (const char* key : {"length", "mass", "com", "inertia", "damping"}) {
      d->Scalar(
          "robot/links/" + std::to_string(j) + "/" + key + " (link " + std::to_string(j + 1) + ")",
          Get(arm_links[j], key), Get(job_links[j], key));
    }
  }
}

void CompareUrdf(const RobotModel& arm, const RobotModel& job, Differences* d) {
  if (arm.dof() != job.dof()) {
    d->Text("robot/urdf: the arm's chain has " + std::to_string(arm.dof()) + " joints, the job's " +
            std::to_string(job.dof()));
    return;
  }
  d->Vector("robot/gravity", arm.gravity, job.gravity);
  for (int j = 0; j < arm.dof(); ++j) {
    const RobotBody& a = arm.bodies[static_cast<std::size_t>(j)];
    const RobotBody& b = job.bodies[static_cast<std::size_t>(j)];
    const std::string joint = "robot/urdf " + JointLabel(job, j) + " ";
    d->Vector(joint + "origin xyz", a.translation, b.translation);
    d->Vector(joint + "origin rpy (rotation)", a.rotation.reshaped(), b.rotation.reshaped());
    d->Vector(joint + "axis", a.axis, b.axis);
    d->Scalar(joint + "mass", a.mass, b.mass);
    d->Vector(joint + "com", a.com, b.com);
    d->Vector(joint + "inertia", a.inertia.reshaped(), b.inertia.reshaped());
    d->Scalar(joint + "damping", a.damping, b.damping);
    d->Scalar(joint + "limit lower", a.lower, b.lower);
    d->Scalar(joint + "limit upper", a.upper, b.upper);
  }
  d->Vector("robot/tip (origin)", arm.tip_translation, job.tip_translation);
}

void CompareActuator(const json& actuator, const std::vector<double>& job_inertia,
                     const json& job_motors, Differences* d) {
  const auto it = actuator.find("joints");
  if (it == actuator.end() || !it->is_array()) return;
  const json& joints = *it;
  if (joints.size() != job_inertia.size()) {
    d->Text("actuator/joints: the arm has " + std::to_string(joints.size()) +
            " actuated joints, the job " + std::to_string(job_inertia.size()));
    return;
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const std::string at = "actuator/joints/" + std::to_string(j) + "/";
    const std::string label = " (joint " + std::to_string(j + 1) + ")";
    if (const double jm = Get(joints[j], "motor_inertia"); !std::isnan(jm)) {
      d->Scalar(std::string(at).append("motor_inertia").append(label), jm, job_inertia[j]);
    }
    const auto motor = joints[j].find("motor");
    const json* job_motor =
        job_motors.is_array() && j < job_motors.size() ? &job_motors[j] : nullptr;
    if (motor == joints[j].end() || !motor->is_object() || job_motor == nullptr ||
        !job_motor->is_object()) {
      continue;  // a motor on one side only: J_T is the job's to compute or not
    }
    for (const char* key : {"resistance", "torque_constant", "gear_ratio"}) {
      d->Scalar(std::string(at).append("motor/").append(key).append(label), Get(*motor, key),
                Get(*job_motor, key));
    }
  }
}

}  // namespace

std::vector<std::string> ModelDifferences(const json& arm_model, const json& job_robot,
                                          const std::vector<double>& job_motor_inertia,
                                          const json& job_motors, double tolerance) {
  Differences d(tolerance);
  try {
    if (!arm_model.is_object() || !arm_model.contains("robot")) {
      d.Text("model: the arm's model has no robot");
      return d.Take();
    }
    const json& arm = arm_model.at("robot");
    const bool arm_urdf = detail::IsUrdfRobot(arm);
    const bool job_urdf = detail::IsUrdfRobot(job_robot);
    if (arm_urdf != job_urdf) {
      d.Text(std::string("robot: the arm is ") + (arm_urdf ? "a URDF chain" : "a planar arm") +
             ", the job's robot " + (job_urdf ? "a URDF chain" : "a planar arm"));
      return d.Take();
    }
    if (arm_urdf) {
      CompareUrdf(detail::ReadUrdfRobot(arm), detail::ReadUrdfRobot(job_robot), &d);
    } else {
      ComparePlanar(arm, job_robot, &d);
    }
    if (const auto actuator = arm_model.find("actuator");
        actuator != arm_model.end() && actuator->is_object()) {
      CompareActuator(*actuator, job_motor_inertia, job_motors, &d);
    }
  } catch (const detail::Failure& failure) {
    d.Text("model: cannot be read: " + failure.error.message);
  } catch (const std::exception& e) {
    d.Text(std::string("model: cannot be read: ") + e.what());
  }
  return d.Take();
}

std::string DescribeModelDifferences(const std::vector<std::string>& differences,
                                     double tolerance) {
  constexpr std::size_t kShown = 4;
  std::string text = "the job's robot is not this arm's (tolerance " + Number(tolerance * 100.0) +
                     " % per parameter): ";
  for (std::size_t i = 0; i < differences.size() && i < kShown; ++i) {
    if (i > 0) text += "; ";
    text += differences[i];
  }
  if (differences.size() > kShown) {
    text += "; and " + std::to_string(differences.size() - kShown) + " more";
  }
  return text;
}

}  // namespace springtune::proto
