// Which springs a dispatch runs, and the reference re-planned for them (spring_choice.hpp).
#include "spring_choice.hpp"

#include <cmath>
#include <exception>
#include <string>
#include <utility>
#include <vector>

#include "json_reader.hpp"
#include "springtune/core/actuation.hpp"
#include "springtune/core/indices.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/result.hpp"
#include "springtune/proto/result_reader.hpp"

namespace springtune::proto::driver {
namespace {

using nlohmann::json;
using proto::detail::Child;
using proto::detail::Describe;
using proto::detail::Expect;
using proto::detail::Fail;
using proto::detail::FormatNumber;
using proto::detail::ReadNumber;

constexpr const char* kPath = "/springs";
constexpr const char* kNamed[] = {"optimal", "rigid", "stiffness_min", "stiffness_max",
                                  "catalogue"};

// A custom spring: a number (K, SEA), null (a rigid SEA joint) or {"stiffness", "preload"}.
InstalledSpring ReadCustom(const json& value, const std::string& path) {
  InstalledSpring s;
  if (value.is_null()) {
    s.rigid = true;
    return s;
  }
  if (value.is_object()) {
    const proto::detail::ObjectReader r(value, path, {"stiffness", "preload"});
    s.stiffness = r.RequireNumber("stiffness", "N·m/rad");
    Expect(s.stiffness >= 0.0, r.PathOf("stiffness"), "a stiffness >= 0 N·m/rad",
           FormatNumber(s.stiffness));
    s.preload = r.OptionalNumber("preload", "rad").value_or(0.0);
    return s;
  }
  s.stiffness = ReadNumber(value, path, "N·m/rad");
  Expect(s.stiffness > 0.0, path, "a stiffness > 0 N·m/rad (null for a rigid joint)",
         FormatNumber(s.stiffness));
  return s;
}

SpringSetting ToSetting(const InstalledSpring& s, bool pea) {
  SpringSetting setting;
  setting.stiffness = s.rigid ? (pea ? 0.0 : kInfinity) : s.stiffness;
  setting.preload = s.preload.value_or(0.0);
  return setting;
}

// The springs of the result's comparison entry `label`.
std::vector<InstalledSpring> NamedSprings(const ResultView& result, const std::string& label,
                                          bool pea) {
  const ResultSprings* entry = nullptr;
  for (const ResultSprings& e : result.comparison) {
    if (e.label == label) entry = &e;
  }
  if (entry == nullptr) {
    Fail("invalid_value", kPath,
         std::string(kPath) + ": the job's result has no \"" + label + "\" springs" +
             (label == "catalogue" ? " (its task gives no stiffness catalogue)" : ""));
  }
  std::vector<InstalledSpring> springs;
  for (std::size_t j = 0; j < entry->stiffness.size(); ++j) {
    InstalledSpring s;
    if (entry->stiffness[j]) {
      s.stiffness = *entry->stiffness[j];
    } else {
      s.rigid = true;  // a SEA at K -> infinity
    }
    if (pea && !s.rigid) {
      s.preload = j < entry->preload.size() && entry->preload[j] ? *entry->preload[j] : 0.0;
    }
    // A rigid PEA joint is one without a parallel spring: K = 0, no preload.
    if (pea && !s.rigid && s.stiffness == 0.0 && label == "rigid") {
      s.rigid = true;
      s.preload.reset();
    }
    springs.push_back(s);
  }
  return springs;
}

// The link trajectory of the job: the task's own, or an optimize task's result `fourier`.
FourierTrajectory LinkTrajectory(const Task& task, const ResultView& result) {
  if (task.kind != Task::Kind::kOptimize) return task.trajectory;
  if (!result.fourier) {
    Fail("missing_field", "/result/fourier",
         "/result/fourier: the result has no trajectory series to re-plan");
  }
  return *result.fourier;
}

std::vector<std::vector<double>> Rows(const Eigen::MatrixXd& m) {
  std::vector<std::vector<double>> rows(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index j = 0; j < m.rows(); ++j) {
    std::vector<double>& row = rows[static_cast<std::size_t>(j)];
    row.reserve(static_cast<std::size_t>(m.cols()));
    for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(m(j, k));
  }
  return rows;
}

}  // namespace

Parsed<SpringChoice> ReadSpringChoice(const json& value) {
  Parsed<SpringChoice> parsed;
  try {
    SpringChoice choice;
    if (value.is_string()) {
      const std::string name = value.get<std::string>();
      bool known = false;
      for (const char* k : kNamed) known = known || name == k;
      if (!known) {
        Fail("invalid_value", kPath,
             std::string(kPath) +
                 ": expected \"optimal\", \"rigid\", \"stiffness_min\", \"stiffness_max\", "
                 "\"catalogue\" or an array of springs, got \"" +
                 name + "\"");
      }
      choice.set = name;
    } else if (value.is_array()) {
      Expect(!value.empty(), kPath, "one spring per joint", "an empty array");
      if (value.size() > static_cast<std::size_t>(kMaxJoints)) {
        Fail("too_large", kPath,
             std::string(kPath) + ": expected at most " + std::to_string(kMaxJoints) +
                 " springs, got " + std::to_string(value.size()));
      }
      choice.set = "custom";
      for (std::size_t j = 0; j < value.size(); ++j) {
        choice.custom.push_back(ReadCustom(value[j], Child(kPath, j)));
      }
    } else {
      Fail("type_error", kPath,
           std::string(kPath) + ": expected a spring set's name or an array of springs, got " +
               Describe(value));
    }
    parsed.message = std::move(choice);
  } catch (const proto::detail::Failure& failure) {
    parsed.error = failure.error;
  } catch (const std::exception& e) {
    parsed.error = Error{"invalid_value", std::string(kPath) + ": " + e.what(), kPath};
  }
  return parsed;
}

}  // namespace springtune::proto::driver

namespace springtune::proto::detail {

using driver::InstalledSpring;

void ReplanForSprings(const Task& task, const ResultView& result,
                      const driver::SpringChoice& choice, driver::Dispatch* d) {
  if (choice.set == "optimal") return;
  const int joints = task.robot.dof();
  const bool pea = task.actuation.type == ActuatorType::kPea;
  std::vector<InstalledSpring> springs;
  if (choice.set == "custom") {
    if (choice.custom.size() != static_cast<std::size_t>(joints)) {
      Fail("mismatch", driver::kPath,
           std::string(driver::kPath) + ": expected " + std::to_string(joints) +
               " springs (one per joint of the job), got " + std::to_string(choice.custom.size()));
    }
    for (std::size_t j = 0; j < choice.custom.size(); ++j) {
      const InstalledSpring& s = choice.custom[j];
      if (!pea && s.preload) {
        Fail("invalid_value", Child(driver::kPath, j),
             Child(driver::kPath, j) +
                 ": a SEA spring is a number (N·m/rad), not an object with preload");
      }
      if (pea && s.rigid) {
        Fail("invalid_value", Child(driver::kPath, j),
             Child(driver::kPath, j) +
                 ": a PEA joint without spring is {\"stiffness\": 0}, not null");
      }
      if (pea && !s.preload) {
        Fail("invalid_value", Child(driver::kPath, j),
             Child(driver::kPath, j) + ": a PEA spring is {\"stiffness\", \"preload\"}");
      }
    }
    springs = choice.custom;
  } else {
    springs = driver::NamedSprings(result, choice.set, pea);
  }

  std::vector<SpringSetting> settings;
  settings.reserve(springs.size());
  for (const InstalledSpring& s : springs) settings.push_back(driver::ToSetting(s, pea));
  const FourierTrajectory trajectory = driver::LinkTrajectory(task, result);
  const int samples = static_cast<int>(d->theta.front().size());
  const TrajectorySamples planned =
      SampleSolution(task.robot, task.actuation, trajectory, settings, samples);
  d->theta = driver::Rows(planned.theta);
  d->q = driver::Rows(planned.q);
  d->tau = driver::Rows(planned.tau);

  // The predictions as the solver makes them: at the result's own integration samples.
  const std::vector<JointSignals> signals =
      ComputeJointSignals(task.robot, task.actuation, trajectory, result.integration_samples);
  IndexSet total{0.0, 0.0, 0.0};
  for (std::size_t j = 0; j < signals.size(); ++j) {
    total += JointIndices(signals[j], task.actuation.type, task.actuation.joints[j], settings[j]);
  }
  d->predicted = IndicesDocument(total);
  d->springs = std::move(springs);
  d->spring_set = choice.set;
}

}  // namespace springtune::proto::detail
