// springtune-sim-arm: a simulated elastic arm that connects to springtuned as an arm driver
// (contract.md "Programs", issue 5). It is the driver SDK (DriverClient) around the simulated
// arm's physics (SimulateArm): the arm's links, motors and actuator type come from a task
// document (--arm FILE: its robot and actuator blocks; its trajectory is not used), its springs
// are fixed (--springs) or set to whatever a dispatch asks (the default: a variable-stiffness
// test bench), and each accepted dispatch is integrated for its cycles, streaming telemetry
// and reporting J1, J2, JT, I_RMS, tracking error and waypoint distances at steady state.
// Its hello announces the arm's model (the task's robot block and motors, so that a job solved
// for another robot is refused "model") and its joint limits (the task's optimize joint_limits,
// else the URDF's), which the SDK enforces before anything moves ("limits").
#include <signal.h>

#include <Eigen/Core>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "springtune/core/trajectory.hpp"
#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_client.hpp"
#include "springtune/drivers/sim_arm.hpp"
#include "springtune/drivers/sim_arm_model.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

#ifndef SPRINGTUNE_VERSION
#define SPRINGTUNE_VERSION "unknown"
#endif

namespace {

namespace driver = springtune::proto::driver;
using springtune::drivers::ExecutionReport;
using springtune::drivers::TelemetrySink;

constexpr const char* kUsage =
    "usage: springtune-sim-arm --server URL --name NAME --arm TASK.json [options]\n"
    "\n"
    "A simulated elastic arm driven by springtuned (proto/DRIVERS.md).\n"
    "  --server URL          the daemon, http://HOST:PORT\n"
    "  --name NAME           the name the arm registers under\n"
    "  --arm TASK.json       a task document whose robot and actuator blocks are the arm\n"
    "  --token TOKEN         bearer token of role driver (default $SPRINGTUNE_TOKEN)\n"
    "  --springs K1,K2,...   fixed springs installed (N·m/rad; 'rigid' for none; PEA: K:q_e);\n"
    "                        default: adjustable springs, set to each dispatch's\n"
    "  --spring-tolerance F  relative stiffness mismatch accepted (default 0.1)\n"
    "  --model-tolerance F   relative difference per robot parameter accepted (default 0.02)\n"
    "  --stiffness-error F   the real springs are (1 + F) x the announced ones (default 0)\n"
    "  --noise STD           Gaussian sensor noise on q and theta, rad (default 0)\n"
    "  --friction TAU        Coulomb friction at every joint, N·m (default 0)\n"
    "  --seed N              noise seed (default 1)\n"
    "  --telemetry-rate HZ   telemetry samples per simulated second (default 200)\n"
    "  --pace X              simulated seconds per wall second (default 0: as fast as it can)\n";

[[noreturn]] void Die(const std::string& what) {
  std::cerr << "springtune-sim-arm: " << what << "\n";
  std::exit(2);
}

double Number(const std::string& flag, const std::string& text) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size() && std::isfinite(v)) return v;
  } catch (const std::exception&) {
  }
  Die(flag + " needs a number, not \"" + text + "\"");
}

// The arm's model as the hello announces it: the task's robot block, and per joint the motor
// inertia and motor of its actuator block.
nlohmann::json ModelOf(const nlohmann::json& task) {
  nlohmann::json joints = nlohmann::json::array();
  for (const auto& joint : task.at("actuator").at("joints")) {
    nlohmann::json one = {{"motor_inertia", joint.at("motor_inertia")}};
    if (joint.contains("motor")) one["motor"] = joint.at("motor");
    joints.push_back(one);
  }
  return {{"robot", task.at("robot")},
          {"actuator", {{"type", task.at("actuator").at("type")}, {"joints", joints}}}};
}

// Position limits per joint: the optimize task's joint_limits, else the URDF's; none when no
// joint has a finite bound.
std::vector<driver::JointLimits> LimitsOf(const springtune::proto::Task& task) {
  std::vector<driver::JointLimits> limits(static_cast<std::size_t>(task.robot.dof()));
  bool any = false;
  for (int j = 0; j < task.robot.dof(); ++j) {
    const auto jj = static_cast<std::size_t>(j);
    double low = task.robot.bodies[jj].lower;
    double high = task.robot.bodies[jj].upper;
    if (jj < task.optimize_task.joint_limits.size()) {
      low = task.optimize_task.joint_limits[jj].min;
      high = task.optimize_task.joint_limits[jj].max;
    }
    if (std::isfinite(low)) limits[jj].position_min = low;
    if (std::isfinite(high)) limits[jj].position_max = high;
    any = any || std::isfinite(low) || std::isfinite(high);
  }
  if (!any) limits.clear();
  return limits;
}

class SimulatedArm : public springtune::drivers::Arm {
 public:
  SimulatedArm(springtune::proto::Task arm, nlohmann::json model, double model_tolerance,
               std::vector<driver::InstalledSpring> fixed, double tolerance,
               springtune::drivers::SimArmOptions options, double pace)
      : task_(std::move(arm)),
        model_(std::move(model)),
        model_tolerance_(model_tolerance),
        limits_(LimitsOf(task_)),
        fixed_(std::move(fixed)),
        tolerance_(tolerance),
        options_(std::move(options)),
        pace_(pace) {
    if (fixed_.empty()) {  // adjustable: starts rigid until a dispatch sets them
      installed_.assign(static_cast<std::size_t>(task_.robot.dof()), driver::InstalledSpring{});
      for (auto& s : installed_) s.rigid = true;
    } else {
      installed_ = fixed_;
    }
  }

  driver::Hello Describe() override {
    driver::Hello h;
    h.joints = task_.robot.dof();
    h.actuator = task_.actuation.type == springtune::ActuatorType::kPea ? "pea" : "sea";
    h.springs = installed_;
    h.adjustable_springs = fixed_.empty();
    h.spring_tolerance = tolerance_;
    h.limits = limits_;
    h.model = model_;
    h.model_tolerance = model_tolerance_;
    h.software = std::string("springtune-sim-arm ") + SPRINGTUNE_VERSION;
    return h;
  }

  bool SetSprings(const std::vector<driver::InstalledSpring>& springs) override {
    if (!fixed_.empty() || springs.size() != installed_.size()) return false;
    installed_ = springs;
    return true;
  }

  ExecutionReport Run(const driver::Dispatch& d, TelemetrySink& sink,
                      const std::atomic<bool>& stop) override {
    using springtune::drivers::SimulateArm;
    const int n = task_.robot.dof();
    const auto samples = static_cast<Eigen::Index>(d.theta.front().size());
    Eigen::MatrixXd q(n, samples), theta(n, samples), tau(n, samples);
    for (int j = 0; j < n; ++j) {
      for (Eigen::Index k = 0; k < samples; ++k) {
        const auto jj = static_cast<std::size_t>(j);
        const auto kk = static_cast<std::size_t>(k);
        q(j, k) = d.q[jj][kk];
        theta(j, k) = d.theta[jj][kk];
        tau(j, k) = d.tau[jj][kk];
      }
    }
    auto reference = springtune::drivers::ReferenceFromSamples(d.period, q, theta, tau);
    for (const auto& w : d.waypoints) {
      reference.waypoints.push_back({w.time, Eigen::Vector3d(w.x, w.y, w.z)});
    }
    // The springs as installed, in the core's terms (rigid: K = ∞ for a SEA, 0 for a PEA).
    std::vector<springtune::SpringSetting> springs;
    const bool pea = task_.actuation.type == springtune::ActuatorType::kPea;
    for (const auto& s : installed_) {
      springtune::SpringSetting setting;
      setting.stiffness = s.rigid ? (pea ? 0.0 : springtune::kInfinity) : s.stiffness;
      setting.preload = s.preload.value_or(0.0);
      springs.push_back(setting);
    }
    const auto model = springtune::drivers::MakeSimArmModel(task_.robot, task_.actuation, springs);
    springtune::drivers::SimArmOptions options = options_;
    options.cycles = d.cycles + 1;  // one warm-up period before the measured ones
    options.warmup_cycles = 1;

    driver::Telemetry batch;
    for (auto* rows : {&batch.q, &batch.theta, &batch.current, &batch.q_d, &batch.theta_d,
                       &batch.tau_d, &batch.tau}) {
      rows->resize(static_cast<std::size_t>(n));
    }
    const auto wall_start = std::chrono::steady_clock::now();
    auto flush = [&] {
      if (batch.t.empty()) return;
      sink.Push(batch);
      batch.t.clear();
      for (auto* rows : {&batch.q, &batch.theta, &batch.current, &batch.q_d, &batch.theta_d,
                         &batch.tau_d, &batch.tau}) {
        for (auto& row : *rows) row.clear();
      }
    };
    const auto summary = SimulateArm(model, reference, options, [&](const auto& s) {
      if (stop.load()) return false;
      batch.t.push_back(s.t);
      // The reference the loop follows at this time, beside what the sensors read.
      const double phase = std::fmod(s.t, d.period);
      const Eigen::MatrixXd q_d = springtune::EvaluateAt(reference.q, phase);
      const Eigen::MatrixXd theta_d = springtune::EvaluateAt(reference.theta, phase);
      const Eigen::MatrixXd tau_d = springtune::EvaluateAt(reference.tau, phase);
      for (int j = 0; j < n; ++j) {
        const auto jj = static_cast<std::size_t>(j);
        batch.q[jj].push_back(s.q(j));
        batch.theta[jj].push_back(s.theta(j));
        batch.current[jj].push_back(std::isfinite(s.current(j)) ? s.current(j) : 0.0);
        batch.q_d[jj].push_back(q_d(j, 0));
        batch.theta_d[jj].push_back(theta_d(j, 0));
        batch.tau_d[jj].push_back(tau_d(j, 0));
        batch.tau[jj].push_back(s.torque(j));
      }
      if (batch.t.size() >= 200) flush();
      if (pace_ > 0.0) {  // hold the simulated clock to the wall clock
        std::this_thread::sleep_until(wall_start +
                                      std::chrono::duration_cast<std::chrono::nanoseconds>(
                                          std::chrono::duration<double>(s.t / pace_)));
      }
      return true;
    });
    flush();
    if (!summary.ok()) return ExecutionReport::Failed(summary.message);
    driver::Report r;
    r.cycles = d.cycles;
    auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    r.measured = {{"J1", number(summary.indices.J1)},
                  {"J2", number(summary.indices.J2)},
                  {"JT", number(summary.indices.JT)}};
    for (const auto& j : summary.joints) {
      r.i_rms.push_back(std::isfinite(j.current_rms) ? j.current_rms : 0.0);
      r.tracking_error.push_back(j.tracking_rms);
    }
    for (const auto& w : summary.waypoints) r.waypoint_distance.push_back(w.distance);
    std::cerr << "springtune-sim-arm: " << summary.BriefReport() << "\n";
    return ExecutionReport::Completed(std::move(r));
  }

 private:
  springtune::proto::Task task_;
  nlohmann::json model_;
  double model_tolerance_;
  std::vector<driver::JointLimits> limits_;
  std::vector<driver::InstalledSpring> fixed_;
  std::vector<driver::InstalledSpring> installed_;
  double tolerance_;
  springtune::drivers::SimArmOptions options_;
  double pace_;
};

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> v = {{"server", ""},
                                          {"name", ""},
                                          {"arm", ""},
                                          {"token", ""},
                                          {"springs", ""},
                                          {"spring-tolerance", "0.1"},
                                          {"model-tolerance", "0.02"},
                                          {"stiffness-error", "0"},
                                          {"noise", "0"},
                                          {"friction", "0"},
                                          {"seed", "1"},
                                          {"telemetry-rate", "200"},
                                          {"pace", "0"}};
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if (arg == "--version") {
      std::cout << "springtune-sim-arm " << SPRINGTUNE_VERSION << "\n";
      return 0;
    }
    if (arg.rfind("--", 0) != 0 || !v.count(arg.substr(2))) {
      Die("unknown option \"" + arg + "\"\n\n" + kUsage);
    }
    if (i + 1 >= argc) Die(arg + " needs a value");
    v[arg.substr(2)] = argv[++i];
  }
  for (const char* required : {"server", "name", "arm"}) {
    if (v[required].empty()) Die(std::string("--") + required + " is required\n\n" + kUsage);
  }
  std::ifstream in(v["arm"]);
  if (!in) Die("--arm " + v["arm"] + ": cannot read the file");
  std::stringstream text;
  text << in.rdbuf();
  std::string task_text = text.str();
  // A URDF robot may name its file relative to the task's folder, as `springtune solve` reads it.
  const std::string& arm_file = v["arm"];
  const std::size_t slash = arm_file.rfind('/');
  const std::string folder = slash == std::string::npos ? "" : arm_file.substr(0, slash + 1);
  if (auto bad = springtune::proto::InlineUrdfFile(&task_text, folder)) {
    Die("--arm " + arm_file + ": " + bad->message);
  }
  auto parsed = springtune::proto::ParseTask(task_text);
  if (!parsed.ok()) {
    Die("--arm " + v["arm"] + ": " + parsed.error->message + " (at " + parsed.error->path + ")");
  }
  const int dof = parsed.task->robot.dof();
  const nlohmann::json model = ModelOf(nlohmann::json::parse(task_text));
  const double model_tolerance = Number("--model-tolerance", v["model-tolerance"]);
  if (!(model_tolerance > 0.0 && model_tolerance <= 1.0))
    Die("--model-tolerance must be in (0, 1]");

  std::vector<driver::InstalledSpring> fixed;
  if (!v["springs"].empty()) {
    std::stringstream list(v["springs"]);
    std::string item;
    while (std::getline(list, item, ',')) {
      driver::InstalledSpring s;
      if (item == "rigid") {
        s.rigid = true;
      } else {
        const auto colon = item.find(':');
        s.stiffness = Number("--springs", item.substr(0, colon));
        if (colon != std::string::npos) s.preload = Number("--springs", item.substr(colon + 1));
        if (!(s.stiffness > 0.0)) Die("--springs: a stiffness must be above 0, not " + item);
      }
      fixed.push_back(s);
    }
    if (static_cast<int>(fixed.size()) != dof) {
      Die("--springs gives " + std::to_string(fixed.size()) + " springs for an arm of " +
          std::to_string(dof) + " joints");
    }
  }
  springtune::drivers::SimArmOptions options;
  options.stiffness_error = Number("--stiffness-error", v["stiffness-error"]);
  options.position_noise_std = Number("--noise", v["noise"]);
  options.noise_seed = static_cast<std::uint64_t>(Number("--seed", v["seed"]));
  const double friction = Number("--friction", v["friction"]);
  if (friction != 0.0) options.coulomb_friction.assign(static_cast<std::size_t>(dof), friction);
  options.telemetry_rate = Number("--telemetry-rate", v["telemetry-rate"]);
  if (const std::string why = options.ValidateFor(dof); !why.empty()) Die(why);
  const double tolerance = Number("--spring-tolerance", v["spring-tolerance"]);
  if (!(tolerance > 0.0 && tolerance <= 1.0)) Die("--spring-tolerance must be in (0, 1]");
  const double pace = Number("--pace", v["pace"]);
  if (pace < 0.0) Die("--pace must be 0 or more");

  SimulatedArm arm(std::move(*parsed.task), model, model_tolerance, fixed, tolerance, options,
                   pace);
  springtune::drivers::DriverOptions driver_options;
  driver_options.server = v["server"];
  driver_options.name = v["name"];
  if (!v["token"].empty()) driver_options.token = v["token"];
  if (const std::string why = driver_options.Validate(); !why.empty()) Die(why);
  // SIGTERM and SIGINT stop the client from a thread of their own (sigwait), not from a
  // signal handler, where Stop() would not be safe to call.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  springtune::drivers::DriverClient client(driver_options, arm);
  std::thread([&client, stop_signals] {
    int sig = 0;
    sigwait(&stop_signals, &sig);
    client.Stop();
  }).detach();
  const auto result = client.Run();
  if (!result.ok()) {
    std::cerr << "springtune-sim-arm: " << result.code << ": " << result.message << "\n";
    return 1;
  }
  return 0;
}
