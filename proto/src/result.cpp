// Stiffness solution (and, for optimize tasks, the optimiser's outcome) -> result document
// (result.hpp). Joint-major arrays throughout: "q" is
// [[q_1(t_0), q_1(t_1), ...], [q_2(t_0), ...]], so a script indexes result.q[joint][sample].
#include "springtune/proto/result.hpp"

#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "plausibility.hpp"
#include "result_fields.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
namespace field = detail::result_field;

json Row(const Eigen::MatrixXd& m, Eigen::Index row) {
  json out = json::array();
  for (Eigen::Index k = 0; k < m.cols(); ++k) out.push_back(NumberOrNull(m(row, k)));
  return out;
}

json JointMajor(const Eigen::MatrixXd& m) {
  json out = json::array();
  for (Eigen::Index j = 0; j < m.rows(); ++j) out.push_back(Row(m, j));
  return out;
}

json Vector(const Eigen::VectorXd& v) {
  json out = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) out.push_back(NumberOrNull(v(k)));
  return out;
}

json Stiffnesses(const std::vector<SpringSetting>& springs) {
  json out = json::array();
  for (const SpringSetting& s : springs) out.push_back(NumberOrNull(s.stiffness));
  return out;
}

json Preloads(const std::vector<SpringSetting>& springs) {
  json out = json::array();
  for (const SpringSetting& s : springs) out.push_back(NumberOrNull(s.preload));
  return out;
}

json PerJoint(const std::vector<IndexSet>& per_joint) {
  json out = json::array();
  for (const IndexSet& s : per_joint) out.push_back(IndicesDocument(s));
  return out;
}

json Sweep(const StiffnessSweep& sweep, bool pea) {
  json out;
  out["stiffness"] = json::array();
  for (double k : sweep.stiffness) out["stiffness"].push_back(NumberOrNull(k));
  if (pea) {
    out["preload"] = json::array();
    for (double p : sweep.preload) out["preload"].push_back(NumberOrNull(p));
  }
  json j1 = json::array(), j2 = json::array(), jt = json::array();
  for (const IndexSet& v : sweep.values) {
    j1.push_back(NumberOrNull(v.J1));
    j2.push_back(NumberOrNull(v.J2));
    jt.push_back(NumberOrNull(v.JT));
  }
  out["J1"] = std::move(j1);
  out["J2"] = std::move(j2);
  out["JT"] = std::move(jt);
  return out;
}

json Entry(const ComparisonEntry& entry, const std::string& label, bool pea) {
  json e;
  e[field::kLabel] = label;
  e[field::kStiffness] = Stiffnesses(entry.springs);
  if (pea) e[field::kPreload] = Preloads(entry.springs);
  e["indices"] = IndicesDocument(entry.total);
  e["per_joint"] = PerJoint(entry.per_joint);
  return e;
}

// The sinusoid's own optimum as a comparison entry: its "optimal" entry, relabelled.
ComparisonEntry OptimalEntry(const StiffnessSolution& solution) {
  for (const ComparisonEntry& entry : solution.comparison) {
    if (entry.label == "optimal") return entry;
  }
  return ComparisonEntry{"optimal", solution.springs, solution.per_joint, solution.indices};
}

// Why a usable result may still not be the optimum, for solver.notes.
const char* StatusNote(OptimizeStatus status) {
  switch (status) {
    case OptimizeStatus::kAcceptable:
      return "the optimiser met its acceptable tolerance, not the full tolerance";
    case OptimizeStatus::kIterationLimit:
      return "the optimiser stopped at its iteration limit (solver.max_iterations): the "
             "trajectory meets the task but may not be the optimum";
    case OptimizeStatus::kTimeLimit:
      return "the optimiser stopped at its time limit (solver.time_limit): the trajectory meets "
             "the task but may not be the optimum";
    case OptimizeStatus::kStopped:
      return "the optimisation was stopped before it converged: the trajectory meets the task "
             "but may not be the optimum";
    default:
      return nullptr;
  }
}

void AddOptimizeOutcome(const Task& task, const StiffnessSolution& solution,
                        const OptimizeOutcome& optimize, double solve_time_ms, json* doc) {
  const bool pea = task.actuation.type == ActuatorType::kPea;
  const OptimizeResult& result = *optimize.result;
  const OptimizeSummary& summary = result.summary;
  json notes = json::array();
  // The time limit is the whole solve's: springs cut short by it end the solve `time_limit`.
  const bool springs_timed_out =
      solution.timed_out || (optimize.sinusoid != nullptr && optimize.sinusoid->timed_out);
  const OptimizeStatus status = springs_timed_out && (summary.status == OptimizeStatus::kSolved ||
                                                      summary.status == OptimizeStatus::kAcceptable)
                                    ? OptimizeStatus::kTimeLimit
                                    : summary.status;
  if (springs_timed_out) {
    notes.push_back(
        "the springs were computed on the integration grid reached at the time limit "
        "(solver.time_limit): their figures may not have converged");
  } else if (const char* note = StatusNote(summary.status)) {
    notes.push_back(note);
  }

  const bool sinusoid = result.has_sinusoid && optimize.sinusoid != nullptr;
  if (sinusoid) {
    const ComparisonEntry entry = OptimalEntry(*optimize.sinusoid);
    (*doc)[field::kComparison].push_back(Entry(entry, "sinusoid", pea));
    const double j_optimal = solution.indices.Get(task.index);
    const double j_sinusoid = entry.total.Get(task.index);
    (*doc)["savings_vs_sinusoid"] =
        j_sinusoid > 0.0 ? NumberOrNull(1.0 - j_optimal / j_sinusoid) : json(nullptr);
    (*doc)["sinusoid"] = {{"fourier", FourierDocument(result.sinusoid)}};
  } else {
    (*doc)["savings_vs_sinusoid"] = nullptr;
    (*doc)["sinusoid"] = nullptr;
    notes.push_back(result.has_sinusoid
                        ? "the best sinusoid was not evaluated, so the comparison has no "
                          "\"sinusoid\" entry"
                        : "no single-harmonic trajectory meets the waypoints and limits, so the "
                          "comparison has no \"sinusoid\" entry");
  }

  json by_harmonics = json::array();
  for (double j : summary.objective_by_harmonics) by_harmonics.push_back(NumberOrNull(j));
  json history = {{"harmonics", json::array()},
                  {"iteration", json::array()},
                  {"objective", json::array()},
                  {"infeasibility", json::array()},
                  {"samples", json::array()}};
  for (const IterationInfo& i : summary.history) {
    history["harmonics"].push_back(i.harmonics);
    history["iteration"].push_back(i.iteration);
    history["objective"].push_back(NumberOrNull(i.objective));
    history["infeasibility"].push_back(NumberOrNull(i.infeasibility));
    history["samples"].push_back(i.samples);
  }
  (*doc)["solver"] = {
      {"status", ToString(status)},
      {"iterations", summary.iterations},
      {"time_ms", NumberOrNull(solve_time_ms)},
      {"optimizer_time_ms", NumberOrNull(summary.time_ms)},
      {"constraint_violation", NumberOrNull(summary.constraint_violation)},
      {"harmonics", summary.harmonics},
      {"objective", NumberOrNull(summary.objective)},
      {"sinusoid_objective",
       result.has_sinusoid ? NumberOrNull(summary.sinusoid_objective) : json(nullptr)},
      {"objective_by_harmonics", std::move(by_harmonics)},
      {"history", std::move(history)},
      {"message", detail::SanitizeUtf8(summary.message)},
      {"notes", std::move(notes)}};
  (*doc)[field::kFourier] = FourierDocument(result.trajectory);
}

// The waypoint a core message is about: the number after the first "waypoint " in it, which
// counts from 1 (messages are for people); the index returned counts from 0.
std::optional<std::size_t> NamedWaypoint(const std::string& message) {
  const std::string word = "waypoint ";
  for (std::size_t at = message.find(word); at != std::string::npos;
       at = message.find(word, at + 1)) {
    std::size_t end = at + word.size();
    std::size_t index = 0;
    bool digits = false;
    while (end < message.size() && std::isdigit(static_cast<unsigned char>(message[end])) &&
           index < 1000000) {
      index = index * 10 + static_cast<std::size_t>(message[end] - '0');
      digits = true;
      ++end;
    }
    if (digits && index >= 1) return index - 1;
  }
  return std::nullopt;
}

}  // namespace

json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json IndicesDocument(const IndexSet& indices) {
  return {{field::kJ1, NumberOrNull(indices.J1)},
          {field::kJ2, NumberOrNull(indices.J2)},
          {field::kJT, NumberOrNull(indices.JT)}};
}

json ResultDocument(const Task& task, const StiffnessSolution& solution,
                    const TrajectorySamples& samples, double solve_time_ms) {
  return ResultDocument(task, solution, samples, solve_time_ms, OptimizeOutcome{});
}

json ResultDocument(const Task& task, const StiffnessSolution& solution,
                    const TrajectorySamples& samples, double solve_time_ms,
                    const OptimizeOutcome& optimize) {
  const bool pea = task.actuation.type == ActuatorType::kPea;
  json doc;
  if (!task.name.empty()) doc["name"] = detail::SanitizeUtf8(task.name);
  doc["index"] = ToString(task.index);
  doc[field::kActuator] = ToString(task.actuation.type);
  doc[field::kJointNames] = task.robot.joint_names();
  json warnings = task.warnings;
  for (const std::string& w : detail::SolutionWarnings(task, solution, samples)) {
    warnings.push_back(w);
  }
  if (solution.timed_out) {
    warnings.push_back("the integration grid stopped doubling at its time limit, on " +
                       std::to_string(solution.integration_samples) +
                       " samples: the figures may not have converged (integration.converged)");
  }
  doc["warnings"] = std::move(warnings);
  doc[field::kStiffness] = Stiffnesses(solution.springs);
  doc[field::kPreload] = pea ? Preloads(solution.springs) : json(nullptr);
  doc[field::kIndices] = IndicesDocument(solution.indices);
  doc["per_joint"] = PerJoint(solution.per_joint);
  doc[field::kSavingsVsRigid] = NumberOrNull(solution.savings_vs_rigid);

  json comparison = json::array();
  for (const ComparisonEntry& entry : solution.comparison) {
    comparison.push_back(Entry(entry, entry.label, pea));
  }
  doc[field::kComparison] = std::move(comparison);

  json sweeps = json::array();
  for (const StiffnessSweep& sweep : solution.sweeps) sweeps.push_back(Sweep(sweep, pea));
  doc["stiffness_sweep"] = std::move(sweeps);

  doc[field::kIntegration] = {{field::kSamples, solution.integration_samples},
                              {"relative_change", NumberOrNull(solution.relative_change)},
                              {"converged", solution.converged},
                              {"timed_out", solution.timed_out}};

  doc[field::kTrajectory] = {{field::kPeriod, NumberOrNull(samples.period)},
                             {"t", Vector(samples.t)},
                             {field::kQ, JointMajor(samples.q)},
                             {"qd", JointMajor(samples.dq)},
                             {"qdd", JointMajor(samples.ddq)},
                             {field::kTheta, JointMajor(samples.theta)},
                             {field::kTau, JointMajor(samples.tau)},
                             {"omega", JointMajor(samples.omega)}};

  if (optimize.result != nullptr) {
    AddOptimizeOutcome(task, solution, optimize, solve_time_ms, &doc);
  } else {
    // The stiffness problem is solved in closed form per joint: there are no iterations.
    doc["solver"] = {
        {"iterations", 0}, {"time_ms", NumberOrNull(solve_time_ms)}, {"status", "solved"}};
  }
  return doc;
}

Error OptimizeError(const Task& task, const OptimizeSummary& summary) {
  const std::string message = detail::SanitizeUtf8(
      summary.message.empty() ? std::string("the trajectory optimisation found no trajectory (") +
                                    ToString(summary.status) + ")"
                              : summary.message);
  if (summary.status != OptimizeStatus::kInfeasible) return Error{"solver_failed", message, ""};
  std::string path = "/trajectory/optimize";
  const auto waypoint = NamedWaypoint(summary.message);
  if (waypoint && *waypoint < task.optimize_task.waypoints.size()) {
    path += "/waypoints/" + std::to_string(*waypoint);
  }
  return Error{"infeasible", path + ": " + message, path};
}

json FourierDocument(const FourierTrajectory& trajectory) {
  json joints = json::array();
  for (int j = 0; j < trajectory.dof(); ++j) {
    json cosines = json::array(), sines = json::array();
    for (int k = 0; k < trajectory.harmonics(); ++k) {
      cosines.push_back(NumberOrNull(trajectory.cos_coeff(j, k)));
      sines.push_back(NumberOrNull(trajectory.sin_coeff(j, k)));
    }
    joints.push_back({{field::kOffset, NumberOrNull(trajectory.offset(j))},
                      {field::kCos, std::move(cosines)},
                      {field::kSin, std::move(sines)}});
  }
  return {{field::kPeriod, NumberOrNull(trajectory.period)}, {field::kJoints, std::move(joints)}};
}

}  // namespace springtune::proto
