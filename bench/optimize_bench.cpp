// Trajectory/spring co-optimisation (physics.md §5, issues 3 and 14), in three parts.
//
// (A) The paper's Table III arm as a new user writes it (links 0.1 m, 0.2 kg, com 0.05 m,
//     inertia m·l²/12, damping 0.01, motor inertia 0.01, K in [1e-4, 10]; T = 2π,
//     q(0) = (1.4, −1.7), q(T/2) = (1.6, 1.7), rest at both), springtune with its automatic
//     harmonics, side by side with two Python baselines at 7 harmonics and 128 samples:
//     bench/baselines/sympy_optimize.py (exact gradients derived by sympy, SLSQP: the peer a
//     lab would write) and scipy_optimize.py (finite-difference gradients). Targets (issue 14):
//     <= 20 ms, J2 <= 8.945e-4, >= 10x the exact-gradient baseline.
// (B) Three SEA J2 tasks at a fixed 6 harmonics and 96 samples for both (the issue-3 figures):
//   table3     Table III on the arm of examples/table3_sea_j2_optimize.json;
//   cartesian  a pick-and-place with the same arm: end effector at (0.1125, 0.069) at t = 0 and
//              (−0.1017, 0.0842) at T/2, elbow up, rest at both;
//   3link      a vertical 3-link arm, T = 2, q(0) = (0.3, 0.6, −0.4), q(1) = (1.2, −0.3, 0.5),
//              rest at both.
// (C) Every `optimize` task of examples/, through the task parser as the daemon runs it:
//     status, harmonics, iterations, objective and time; targets (issue 14): solved (or
//     acceptable) within 2 s, the torque-limited, JT high-gear and three-link tasks <= 100 ms,
//     the URDF 6-DoF task <= 1 s.
// springtune runs >= 10 times per task (median and p10–p90 of the wall time of
// OptimizeTrajectory); the baselines >= 3 times through popen (their own timer covers the
// optimisation only; sympy's derivation is reported apart, as a CasADi user builds the graph
// once; the wall time with interpreter start-up is printed beside). For the Cartesian task the
// baselines get the joint waypoints springtune resolves. Every returned trajectory is
// evaluated by springtune's own converged evaluator (SolveStiffness(...).indices.J2), so the
// objective ratio compares like with like.
//
// Usage: bench_optimize [--runs N] [--baseline-runs N] [--python PATH] [--no-baseline]
//                       [--dump DIR] [--task NAME] [--part A|B|C]
// --dump writes every returned trajectory as a contract Fourier document, DIR/TASK_SOLVER.json.
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "springtune/core/dynamics.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "springtune/core/trajectory.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

#ifndef SPRINGTUNE_SOURCE_DIR
#define SPRINGTUNE_SOURCE_DIR "."
#endif
#ifndef SPRINGTUNE_BENCH_PYTHON
#define SPRINGTUNE_BENCH_PYTHON "python3"
#endif

using namespace springtune;
using nlohmann::json;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct BenchCase {
  std::string name;
  ArmModel arm;
  Actuation actuation;
  TrajectoryTask task;
  int harmonics = 6, samples = 96;                    // springtune's (0: automatic, default)
  int baseline_harmonics = 6, baseline_samples = 96;  // the baselines'
  double target_ms = 0.0;                             // 0: none
  double target_objective = 0.0;                      // J2 at most this (0: none)
  double target_ratio = 0.0;  // at least this × faster than the exact-gradient baseline
};

Actuation SeaActuation(int dof, double motor_inertia, double k_min, double k_max) {
  Actuation act;
  act.type = ActuatorType::kSea;
  for (int j = 0; j < dof; ++j) {
    JointActuator a;
    a.motor_inertia = motor_inertia;
    a.k_min = k_min;
    a.k_max = k_max;
    act.joints.push_back(a);
  }
  return act;
}

// The Table III arm: from examples/table3_sea_j2_optimize.json when a colleague has written it
// (robot and actuator only), else the values of examples/README.md.
void Table3Arm(ArmModel* arm, Actuation* act, std::string* source) {
  const std::string path =
      std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table3_sea_j2_optimize.json";
  std::ifstream in(path);
  if (in) {
    try {
      const json doc = json::parse(in);
      ArmModel a;
      a.plane = doc.at("robot").value("plane", std::string("horizontal")) == "vertical"
                    ? Plane::kVertical
                    : Plane::kHorizontal;
      for (const json& l : doc.at("robot").at("links")) {
        a.links.push_back(Link{l.at("length").get<double>(), l.at("mass").get<double>(),
                               l.at("com").get<double>(), l.at("inertia").get<double>(),
                               l.value("damping", 0.0)});
      }
      Actuation x;
      x.type = ActuatorType::kSea;
      for (const json& jt : doc.at("actuator").at("joints")) {
        JointActuator ja;
        ja.motor_inertia = jt.at("motor_inertia").get<double>();
        const json& k = jt.at("stiffness");
        ja.k_min = k.value("min", 0.0);
        ja.k_max = k.contains("max") ? k.at("max").get<double>() : kInfinity;
        x.joints.push_back(ja);
      }
      if (doc.value("index", std::string("J2")) == "J2" &&
          doc.at("actuator").value("type", std::string("sea")) == "sea" && a.dof() == 2 &&
          x.joints.size() == 2) {
        *arm = a;
        *act = x;
        *source = "examples/table3_sea_j2_optimize.json";
        return;
      }
      std::fprintf(stderr, "note: %s is not a 2-link SEA J2 task; using the built-in arm\n",
                   path.c_str());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "note: cannot read %s (%s); using the built-in arm\n", path.c_str(),
                   e.what());
    }
  }
  arm->plane = Plane::kHorizontal;
  arm->links = {Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}, Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}};
  *act = SeaActuation(2, 0.01, 0.05, 0.82);
  *source = "built in (examples/README.md values)";
}

Waypoint JointWaypoint(double time, std::vector<double> q) {
  Waypoint w;
  w.time = time;
  w.q = Eigen::Map<const Eigen::VectorXd>(q.data(), static_cast<Eigen::Index>(q.size()));
  w.rest = true;
  return w;
}

Waypoint PointWaypoint(double time, double x, double y) {
  Waypoint w;
  w.time = time;
  w.point = Eigen::Vector3d(x, y, 0.0);
  w.elbow = Elbow::kUp;
  w.rest = true;
  return w;
}

// Part A: the paper's Table III arm with uniform-bar links, as the issue states it.
BenchCase PaperTable3() {
  BenchCase c;
  c.name = "table3_auto";
  c.arm.plane = Plane::kHorizontal;
  const Link bar{0.10, 0.2, 0.05, 0.2 * 0.10 * 0.10 / 12.0, 0.01};
  c.arm.links = {bar, bar};
  c.actuation = SeaActuation(2, 0.01, 1e-4, 10.0);
  c.task.period = 2.0 * kPi;
  c.task.waypoints = {JointWaypoint(0.0, {1.4, -1.7}), JointWaypoint(kPi, {1.6, 1.7})};
  c.harmonics = 0;  // automatic
  c.samples = 0;
  c.baseline_harmonics = 7;
  c.baseline_samples = 128;
  c.target_ms = 20.0;
  c.target_objective = 8.945e-4;
  c.target_ratio = 10.0;
  return c;
}

// Part B.
std::vector<BenchCase> Cases(std::string* arm_source) {
  std::vector<BenchCase> cases;
  ArmModel arm2;
  Actuation act2;
  Table3Arm(&arm2, &act2, arm_source);
  {
    BenchCase c;
    c.name = "table3";
    c.arm = arm2;
    c.actuation = act2;
    c.task.period = 2.0 * kPi;
    c.task.waypoints = {JointWaypoint(0.0, {1.4, -1.7}), JointWaypoint(kPi, {1.6, 1.7})};
    c.target_ms = 100.0;
    cases.push_back(c);
  }
  {
    BenchCase c;
    c.name = "cartesian";
    c.arm = arm2;
    c.actuation = act2;
    c.task.period = 2.0 * kPi;
    c.task.waypoints = {PointWaypoint(0.0, 0.1125, 0.069), PointWaypoint(kPi, -0.1017, 0.0842)};
    cases.push_back(c);
  }
  {
    BenchCase c;
    c.name = "3link";
    c.arm.plane = Plane::kVertical;
    c.arm.links = {Link{0.30, 1.5, 0.12, 0.012, 0.05}, Link{0.25, 0.9, 0.10, 0.006, 0.03},
                   Link{0.15, 0.4, 0.08, 0.001, 0.02}};
    c.actuation = SeaActuation(3, 0.05, 1.0, 200.0);
    c.task.period = 2.0;
    c.task.waypoints = {JointWaypoint(0.0, {0.3, 0.6, -0.4}), JointWaypoint(1.0, {1.2, -0.3, 0.5})};
    cases.push_back(c);
  }
  return cases;
}

// Linear-interpolation percentile of unsorted values.
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double x = p * static_cast<double>(v.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(x));
  const size_t k = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[k] - v[i]);
}

// J2 of a trajectory with its optimal springs on springtune's converged grid.
double EvaluateJ2(const BenchCase& c, const FourierTrajectory& traj) {
  StiffnessOptions opt;
  opt.sweep_points = 0;
  return SolveStiffness(c.arm, c.actuation, CostIndex::kJ2, traj, opt).indices.J2;
}

// Largest waypoint error of a trajectory against the joint waypoints: |q − q_i| and, at rests,
// |q̇| (rad, rad/s).
double WaypointViolation(const FourierTrajectory& traj, const std::vector<Waypoint>& joint_wps) {
  double worst = 0.0;
  for (const Waypoint& w : joint_wps) {
    const Eigen::MatrixXd d = EvaluateAt(traj, w.time);
    worst = std::max(worst, (d.col(0) - *w.q).cwiseAbs().maxCoeff());
    if (w.rest) worst = std::max(worst, d.col(1).cwiseAbs().maxCoeff());
  }
  return worst;
}

// Joint-space waypoints of a task as springtune resolves them (ResolveWaypoints: the
// InverseKinematics2 solution of a Cartesian point, with each angle's 2π representative nearest
// to the previous waypoint's), so that both solvers face the same joint-space problem.
std::vector<Waypoint> JointWaypoints(const BenchCase& c) {
  std::vector<Waypoint> out;
  const std::string error = ResolveWaypoints(c.arm, c.task, &out);
  if (!error.empty()) throw std::runtime_error(c.name + ": " + error);
  return out;
}

// Where ResolveWaypoints chose another 2π representative than InverseKinematics2 returns.
std::string RepresentativeNote(const BenchCase& c) {
  const std::vector<Waypoint> resolved = JointWaypoints(c);
  std::ostringstream note;
  for (std::size_t i = 0; i < c.task.waypoints.size(); ++i) {
    const Waypoint& w = c.task.waypoints[i];
    if (!w.point) continue;
    std::array<double, 2> q{};
    InverseKinematics2(c.arm, {(*w.point)(0), (*w.point)(1)}, w.elbow, &q);
    for (int j = 0; j < 2; ++j) {
      if (std::fabs(q[j] - (*resolved[i].q)(j)) > 1e-9) {
        note << (note.tellp() > 0 ? "; " : "") << "waypoint " << i << " joint " << j
             << ": InverseKinematics2 " << q[j] << ", resolved " << (*resolved[i].q)(j);
      }
    }
  }
  return note.str();
}

json TaskDocument(const BenchCase& c, const std::vector<Waypoint>& joint_wps) {
  json links = json::array();
  for (const Link& l : c.arm.links) {
    links.push_back({{"length", l.length},
                     {"mass", l.mass},
                     {"com", l.com},
                     {"inertia", l.inertia},
                     {"damping", l.damping}});
  }
  json joints = json::array();
  for (const JointActuator& a : c.actuation.joints) {
    json k = {{"min", a.k_min}};
    if (std::isfinite(a.k_max)) k["max"] = a.k_max;
    joints.push_back({{"motor_inertia", a.motor_inertia}, {"stiffness", k}});
  }
  json wps = json::array();
  for (const Waypoint& w : joint_wps) {
    wps.push_back({{"time", w.time},
                   {"q", std::vector<double>(w.q->data(), w.q->data() + w.q->size())},
                   {"rest", w.rest}});
  }
  return {
      {"name", "bench_optimize " + c.name},
      {"robot",
       {{"plane", c.arm.plane == Plane::kVertical ? "vertical" : "horizontal"}, {"links", links}}},
      {"actuator", {{"type", "sea"}, {"joints", joints}}},
      {"index", "J2"},
      {"trajectory", {{"optimize", {{"period", c.task.period}, {"waypoints", wps}}}}}};
}

FourierTrajectory FourierFromJson(const json& f) {
  FourierTrajectory t;
  t.period = f.at("period").get<double>();
  const json& joints = f.at("joints");
  const int n = static_cast<int>(joints.size());
  int h = 0;
  for (const json& j : joints) h = std::max<int>(h, static_cast<int>(j.at("cos").size()));
  t.offset = Eigen::VectorXd(n);
  t.cos_coeff = Eigen::MatrixXd::Zero(n, h);
  t.sin_coeff = Eigen::MatrixXd::Zero(n, h);
  for (int j = 0; j < n; ++j) {
    t.offset(j) = joints[j].at("offset").get<double>();
    const std::vector<double> cs = joints[j].at("cos").get<std::vector<double>>();
    const std::vector<double> sn = joints[j].at("sin").get<std::vector<double>>();
    for (size_t k = 0; k < cs.size(); ++k) t.cos_coeff(j, static_cast<int>(k)) = cs[k];
    for (size_t k = 0; k < sn.size(); ++k) t.sin_coeff(j, static_cast<int>(k)) = sn[k];
  }
  return t;
}

json FourierToJson(const FourierTrajectory& t) {
  json joints = json::array();
  for (int j = 0; j < t.dof(); ++j) {
    std::vector<double> cs(t.harmonics()), sn(t.harmonics());
    for (int k = 0; k < t.harmonics(); ++k) {
      cs[k] = t.cos_coeff(j, k);
      sn[k] = t.sin_coeff(j, k);
    }
    joints.push_back({{"offset", t.offset(j)}, {"cos", cs}, {"sin", sn}});
  }
  return {{"period", t.period}, {"joints", joints}};
}

struct RunStats {
  bool ok = false;
  std::string note;
  std::vector<double> ms;         // per run: the solver's time (springtune: wall of the call)
  std::vector<double> wall_ms;    // baseline only: popen wall time, interpreter start-up included
  std::vector<double> derive_ms;  // sympy baseline only: the symbolic derivation
  std::vector<double> iterations;
  double objective = std::nan("");  // the solver's own figure (last run)
  double evaluated = std::nan("");  // springtune's converged J2 of the returned trajectory
  double violation = std::nan("");
  double sinusoid = std::nan("");  // the evaluated J2 of the best sinusoid (springtune's)
  std::vector<double> stiffness;
  std::string status;
  json fourier;  // the returned trajectory
};

RunStats RunSpringtune(const BenchCase& c, int runs) {
  RunStats st;
  OptimizeOptions options;
  options.harmonics = c.harmonics;
  options.samples = c.samples;
  OptimizeResult last;
  try {
    last = OptimizeTrajectory(c.arm, c.actuation, CostIndex::kJ2, c.task, options);  // warm-up
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      OptimizeResult res = OptimizeTrajectory(c.arm, c.actuation, CostIndex::kJ2, c.task, options);
      const auto t1 = std::chrono::steady_clock::now();
      st.ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      st.iterations.push_back(res.summary.iterations);
      last = std::move(res);
    }
  } catch (const std::exception& e) {
    st.note = std::string("exception: ") + e.what();
    return st;
  }
  st.status = ToString(last.summary.status);
  st.objective = last.summary.objective;
  if (!last.summary.usable()) {
    st.note = "not usable: " + last.summary.message;
    return st;
  }
  st.ok = true;
  st.fourier = FourierToJson(last.trajectory);
  st.evaluated = EvaluateJ2(c, last.trajectory);
  if (last.has_sinusoid) st.sinusoid = EvaluateJ2(c, last.sinusoid);
  st.violation = WaypointViolation(last.trajectory, JointWaypoints(c));
  StiffnessOptions so;
  so.sweep_points = 0;
  for (const SpringSetting& s :
       SolveStiffness(c.arm, c.actuation, CostIndex::kJ2, last.trajectory, so).springs) {
    st.stiffness.push_back(s.stiffness);
  }
  return st;
}

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'')
      out += "'\\''";
    else
      out += ch;
  }
  return out + "'";
}

// script: bench/baselines/scipy_optimize.py or sympy_optimize.py (the same command line).
RunStats RunBaseline(const BenchCase& c, const std::string& python, const std::string& script_name,
                     int runs) {
  RunStats st;
  std::vector<Waypoint> joint_wps;
  try {
    joint_wps = JointWaypoints(c);
  } catch (const std::exception& e) {
    st.note = e.what();
    return st;
  }
  const std::string task_path =
      "/tmp/springtune_bench_optimize_" + std::to_string(getpid()) + "_" + c.name + ".json";
  const int harmonics = c.baseline_harmonics;
  const int samples = c.baseline_samples;
  {
    std::ofstream out(task_path);
    out << TaskDocument(c, joint_wps).dump(1) << "\n";
    if (!out) {
      st.note = "cannot write " + task_path;
      return st;
    }
  }
  const std::string script = std::string(SPRINGTUNE_SOURCE_DIR) + "/bench/baselines/" + script_name;
  const std::string cmd = ShellQuote(python) + " " + ShellQuote(script) + " " +
                          ShellQuote(task_path) + " --harmonics " + std::to_string(harmonics) +
                          " --samples " + std::to_string(samples);
  json last;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) {
      st.note = "popen failed";
      break;
    }
    std::string text;
    char buf[4096];
    size_t got;
    while ((got = std::fread(buf, 1, sizeof buf, pipe)) > 0) text.append(buf, got);
    const int rc = pclose(pipe);
    const auto t1 = std::chrono::steady_clock::now();
    if (rc != 0) {
      st.note = "baseline exited with status " + std::to_string(rc) + " (" + cmd + ")";
      break;
    }
    try {
      last = json::parse(text);
    } catch (const std::exception& e) {
      st.note = std::string("unreadable baseline output: ") + e.what();
      break;
    }
    st.ms.push_back(last.at("time_ms").get<double>());
    st.wall_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    st.iterations.push_back(last.at("iterations").get<double>());
    if (last.contains("derive_ms")) st.derive_ms.push_back(last.at("derive_ms").get<double>());
  }
  std::remove(task_path.c_str());
  if (st.ms.size() != static_cast<size_t>(runs)) return st;
  st.objective = last.at("objective").get<double>();
  st.status = last.value("success", false) ? "success" : "failure";
  try {
    st.fourier = last.at("fourier");
    const FourierTrajectory traj = FourierFromJson(st.fourier);
    st.evaluated = EvaluateJ2(c, traj);
    st.violation = WaypointViolation(traj, joint_wps);
    StiffnessOptions so;
    so.sweep_points = 0;
    for (const SpringSetting& s :
         SolveStiffness(c.arm, c.actuation, CostIndex::kJ2, traj, so).springs) {
      st.stiffness.push_back(s.stiffness);
    }
    st.ok = true;
  } catch (const std::exception& e) {
    st.note = std::string("cannot evaluate the baseline's trajectory: ") + e.what();
  }
  if (!last.value("success", false)) st.note = "SLSQP: " + last.value("message", std::string());
  return st;
}

std::string Stiffness(const std::vector<double>& k) {
  std::ostringstream s;
  for (size_t i = 0; i < k.size(); ++i) s << (i ? "/" : "") << k[i];
  return s.str();
}

void PrintRow(const std::string& name, const char* solver, const RunStats& st) {
  if (st.ms.empty()) {
    std::printf("%-12s %-12s  (no runs: %s)\n", name.c_str(), solver, st.note.c_str());
    return;
  }
  std::printf("%-12s %-12s %4zu %10.2f %9.2f %9.2f %6.0f %13.7g %13.7g %9.1e  %s  %s\n",
              name.c_str(), solver, st.ms.size(), Percentile(st.ms, 0.5), Percentile(st.ms, 0.1),
              Percentile(st.ms, 0.9), Percentile(st.iterations, 0.5), st.objective, st.evaluated,
              st.violation, Stiffness(st.stiffness).c_str(), st.status.c_str());
  if (!st.wall_ms.empty()) {
    std::printf("%-12s %-12s      wall incl. interpreter start-up: median %.1f ms", "", "",
                Percentile(st.wall_ms, 0.5));
    if (!st.derive_ms.empty()) {
      std::printf(" (of which the symbolic derivation %.1f ms)", Percentile(st.derive_ms, 0.5));
    }
    std::printf("\n");
  }
  if (!st.note.empty()) std::printf("%-12s %-12s      note: %s\n", "", "", st.note.c_str());
}

int IntArg(int argc, char** argv, int* i) {
  if (*i + 1 >= argc) {
    std::fprintf(stderr, "%s needs a value\n", argv[*i]);
    std::exit(2);
  }
  return std::atoi(argv[++*i]);
}

}  // namespace

// Part C: one example task, parsed as the daemon parses it (URDF files inlined).
proto::Task LoadExample(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::string task = text.str();
  if (auto bad = proto::InlineUrdfFile(&task, path.parent_path().string())) {
    throw std::runtime_error(path.filename().string() + ": " + bad->message);
  }
  proto::ParsedTask parsed = proto::ParseTask(task);
  if (!parsed.ok())
    throw std::runtime_error(path.filename().string() + ": " + parsed.error->message);
  return std::move(*parsed.task);
}

// Part C's targets: 2 s for every task, tighter for the ones the issue names.
double ExampleTargetMs(const std::string& name) {
  if (name == "table3_torque_limited_optimize.json" || name == "jt_high_gear_optimize.json" ||
      name == "three_link_optimize.json") {
    return 100.0;
  }
  if (name == "urdf_ur5_optimize.json") return 1000.0;
  return 2000.0;
}

bool RunExamples(int runs, const std::string& only) {
  std::vector<std::filesystem::path> files;
  for (const auto& e :
       std::filesystem::directory_iterator(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples")) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".json" && name.find("optimize") != std::string::npos &&
        (only.empty() || name.rfind(only, 0) == 0)) {
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  std::printf("\n(C) every optimize task of examples/, %d runs each\n", runs);
  std::printf("%-36s %5s %10s %9s %9s %6s %5s %11s %14s  %s\n", "task", "index", "median_ms",
              "p10_ms", "p90_ms", "iters", "harm", "status", "objective", "target");
  bool all_met = true;
  for (const auto& path : files) {
    const std::string name = path.filename().string();
    proto::Task task;
    try {
      task = LoadExample(path);
    } catch (const std::exception& e) {
      std::printf("%-36s %s\n", name.c_str(), e.what());
      all_met = false;
      continue;
    }
    OptimizeResult last = OptimizeTrajectory(task.robot, task.actuation, task.index,
                                             task.optimize_task, task.optimize_options);
    std::vector<double> ms;
    for (int r = 0; r < runs; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      last = OptimizeTrajectory(task.robot, task.actuation, task.index, task.optimize_task,
                                task.optimize_options);
      ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
    const double target = ExampleTargetMs(name);
    const OptimizeStatus status = last.summary.status;
    const bool ended = status == OptimizeStatus::kSolved || status == OptimizeStatus::kAcceptable;
    const bool met = ended && Percentile(ms, 0.5) <= target;
    all_met &= met;
    std::printf("%-36s %5s %10.2f %9.2f %9.2f %6d %5d %11s %14.8g  <= %.0f ms, solved: %s\n",
                name.c_str(), ToString(task.index), Percentile(ms, 0.5), Percentile(ms, 0.1),
                Percentile(ms, 0.9), last.summary.iterations, last.summary.harmonics,
                ToString(status), last.summary.objective, target, met ? "ok" : "MISSED");
    std::fflush(stdout);
  }
  return all_met;
}

int main(int argc, char** argv) {
  mallopt(M_TRIM_THRESHOLD, 256 << 20);  // keep the heap, as the daemon's workers do
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  int runs = 30, baseline_runs = 5;
  bool baseline = true;
  std::string python = SPRINGTUNE_BENCH_PYTHON;
  std::string dump_dir;
  std::string only;  // run one task only
  std::string part;  // A, B or C; all when empty
  if (const char* env = std::getenv("SPRINGTUNE_PYTHON")) python = env;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs")
      runs = std::max(1, IntArg(argc, argv, &i));
    else if (a == "--baseline-runs")
      baseline_runs = std::max(1, IntArg(argc, argv, &i));
    else if (a == "--no-baseline")
      baseline = false;
    else if (a == "--python" && i + 1 < argc)
      python = argv[++i];
    else if (a == "--dump" && i + 1 < argc)
      dump_dir = argv[++i];
    else if (a == "--task" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--part" && i + 1 < argc)
      part = argv[++i];
    else {
      std::fprintf(stderr,
                   "usage: %s [--runs N] [--baseline-runs N] [--python PATH] [--no-baseline] "
                   "[--dump DIR] [--task NAME] [--part A|B|C]\n",
                   argv[0]);
      return 2;
    }
  }

  std::string arm_source;
  std::vector<BenchCase> cases;
  if (part.empty() || part == "A") cases.push_back(PaperTable3());
  if (part.empty() || part == "B") {
    for (BenchCase& c : Cases(&arm_source)) cases.push_back(std::move(c));
  }
  std::printf("springtune co-optimisation (SEA, J2), one thread\n");
  if (!arm_source.empty()) std::printf("(B) Table III arm: %s\n", arm_source.c_str());
  std::printf(
      "baselines: %s %s/bench/baselines/{sympy,scipy}_optimize.py (SLSQP; exact gradients "
      "by sympy, finite differences)\n\n",
      baseline ? python.c_str() : "(skipped)", SPRINGTUNE_SOURCE_DIR);
  std::printf("%-12s %-12s %4s %10s %9s %9s %6s %13s %13s %9s  %s\n", "task", "solver", "runs",
              "median_ms", "p10_ms", "p90_ms", "iters", "objective", "J2_evaluated", "waypt_err",
              "K_opt / status");

  struct Summary {
    const BenchCase* c;
    RunStats st, exact, fd;
  };
  std::vector<Summary> summaries;
  for (const BenchCase& c : cases) {
    if (!only.empty() && c.name != only) continue;
    Summary s{&c, RunSpringtune(c, runs), {}, {}};
    const std::string grid = c.harmonics == 0 ? "auto" : std::to_string(c.harmonics) + "H";
    PrintRow(c.name, ("springtune/" + grid).c_str(), s.st);
    if (baseline) {
      s.exact = RunBaseline(c, python, "sympy_optimize.py", baseline_runs);
      PrintRow(c.name, ("sympy/" + std::to_string(c.baseline_harmonics) + "H").c_str(), s.exact);
      s.fd = RunBaseline(c, python, "scipy_optimize.py", baseline_runs);
      PrintRow(c.name, ("scipy-fd/" + std::to_string(c.baseline_harmonics) + "H").c_str(), s.fd);
    }
    try {
      const std::string note = RepresentativeNote(c);
      if (!note.empty()) std::printf("%-12s note: 2π representatives: %s\n", "", note.c_str());
    } catch (const std::exception& e) {
      std::printf("%-12s note: %s\n", "", e.what());
    }
    if (!dump_dir.empty()) {
      for (const auto& [solver, st] : {std::pair<const char*, const RunStats*>{"springtune", &s.st},
                                       {"sympy", &s.exact},
                                       {"scipy", &s.fd}}) {
        if (st->fourier.is_null()) continue;
        std::ofstream(dump_dir + "/" + c.name + "_" + solver + ".json")
            << st->fourier.dump(1) << "\n";
      }
    }
    std::fflush(stdout);
    summaries.push_back(std::move(s));
  }

  bool all_met = true;
  if (!summaries.empty()) {
    std::printf("\n%-12s %10s %11s %11s %11s %13s %13s %9s   %s\n", "task", "springtune",
                "vs_sympy", "vs_scipy_fd", "wall_ratio", "J2_ratio", "sinusoid_J2", "vs_sinus",
                "targets");
    std::printf("%-12s %10s %11s %11s %11s %13s %13s %9s\n", "", "median_ms", "time ratio",
                "time ratio", "(sympy)", "st/sympy", "(evaluated)", "st");
  }
  for (const Summary& s : summaries) {
    const BenchCase& c = *s.c;
    const double st_ms = s.st.ms.empty() ? std::nan("") : Percentile(s.st.ms, 0.5);
    auto ratio = [&](const RunStats& b) {
      return b.ms.empty() ? std::nan("") : Percentile(b.ms, 0.5) / st_ms;
    };
    const double wall_ratio =
        s.exact.wall_ms.empty() ? std::nan("") : Percentile(s.exact.wall_ms, 0.5) / st_ms;
    const double obj_ratio = s.st.evaluated / s.exact.evaluated;
    std::string targets;
    auto add = [&](bool met, const std::string& what) {
      all_met &= met;
      targets += (targets.empty() ? "" : ", ") + what + (met ? " ok" : " MISSED");
    };
    if (c.target_ms > 0.0)
      add(st_ms <= c.target_ms, "<= " + std::to_string(int(c.target_ms)) + " ms");
    if (c.target_objective > 0.0) add(s.st.evaluated <= c.target_objective, "J2 target");
    if (baseline && c.target_ratio > 0.0) {
      add(ratio(s.exact) >= c.target_ratio,
          ">= " + std::to_string(int(c.target_ratio)) + "x sympy");
    }
    if (baseline) add(obj_ratio <= 1.0 + 1e-6 && s.st.ok && s.exact.ok, "J2 no worse than sympy's");
    const double vs_sinus = 1.0 - s.st.evaluated / s.st.sinusoid;
    std::printf("%-12s %10.2f %10.1fx %10.1fx %10.1fx %13.6f %13.6g %8.1f%%   %s\n", c.name.c_str(),
                st_ms, ratio(s.exact), ratio(s.fd), wall_ratio, obj_ratio, s.st.sinusoid,
                -100.0 * vs_sinus, targets.c_str());
  }
  if (!summaries.empty()) {
    std::printf(
        "\n(J2_ratio: springtune's converged J2 of both returned trajectories, each with its "
        "optimal springs; time ratios: each baseline's own optimisation timer)\n");
  }
  if (part.empty() || part == "C") all_met &= RunExamples(runs, only);
  std::printf("%s\n", all_met ? "all targets met" : "some targets MISSED");
  return 0;
}
