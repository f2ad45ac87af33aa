// Stiffness solution -> result document (result.hpp). Joint-major arrays throughout: "q" is
// [[q_1(t_0), q_1(t_1), ...], [q_2(t_0), ...]], so a script indexes result.q[joint][sample].
#include "springtune/proto/result.hpp"

#include <cmath>
#include <string>
#include <vector>

#include "json_reader.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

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

}  // namespace

json NumberOrNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

json IndicesDocument(const IndexSet& indices) {
  return {{"J1", NumberOrNull(indices.J1)},
          {"J2", NumberOrNull(indices.J2)},
          {"JT", NumberOrNull(indices.JT)}};
}

json ResultDocument(const Task& task, const StiffnessSolution& solution,
                    const TrajectorySamples& samples, double solve_time_ms) {
  const bool pea = task.actuation.type == ActuatorType::kPea;
  json doc;
  if (!task.name.empty()) doc["name"] = detail::SanitizeUtf8(task.name);
  doc["index"] = ToString(task.index);
  doc["actuator"] = ToString(task.actuation.type);
  doc["stiffness"] = Stiffnesses(solution.springs);
  doc["preload"] = pea ? Preloads(solution.springs) : json(nullptr);
  doc["indices"] = IndicesDocument(solution.indices);
  doc["per_joint"] = PerJoint(solution.per_joint);
  doc["savings_vs_rigid"] = NumberOrNull(solution.savings_vs_rigid);

  json comparison = json::array();
  for (const ComparisonEntry& entry : solution.comparison) {
    json e;
    e["label"] = entry.label;
    e["stiffness"] = Stiffnesses(entry.springs);
    if (pea) e["preload"] = Preloads(entry.springs);
    e["indices"] = IndicesDocument(entry.total);
    e["per_joint"] = PerJoint(entry.per_joint);
    comparison.push_back(std::move(e));
  }
  doc["comparison"] = std::move(comparison);

  json sweeps = json::array();
  for (const StiffnessSweep& sweep : solution.sweeps) sweeps.push_back(Sweep(sweep, pea));
  doc["stiffness_sweep"] = std::move(sweeps);

  doc["integration"] = {{"samples", solution.integration_samples},
                        {"relative_change", NumberOrNull(solution.relative_change)},
                        {"converged", solution.converged}};

  doc["trajectory"] = {{"period", NumberOrNull(samples.period)},
                       {"t", Vector(samples.t)},
                       {"q", JointMajor(samples.q)},
                       {"qd", JointMajor(samples.dq)},
                       {"qdd", JointMajor(samples.ddq)},
                       {"theta", JointMajor(samples.theta)},
                       {"tau", JointMajor(samples.tau)},
                       {"omega", JointMajor(samples.omega)}};

  // The stiffness problem is solved in closed form per joint: there are no iterations.
  doc["solver"] = {
      {"iterations", 0}, {"time_ms", NumberOrNull(solve_time_ms)}, {"status", "solved"}};
  return doc;
}

}  // namespace springtune::proto
