// Robots from URDF beside the planar arm (issue 13): the stiffness-only solve and the
// co-optimisation on the UR5-class 6-DoF arm (examples/urdf_ur5_*.json) and the 3-DoF spatial
// arm, with the planar Table II / Table III figures in the same run so that a regression of the
// planar path shows. Each task is read as the CLI reads it (URDF file inlined, one parse).
//
// One stiffness solve = the kinematics on the grid, the load and its exact derivatives (the
// Taylor-mode Newton–Euler kernel: spatial for URDF robots, planar for the planar arm) and the
// optimal spring of every joint for the task's index, at 256 samples (no grid
// refinement, no comparison table: what bench_stiffness times). One optimisation =
// OptimizeTrajectory as `springtune solve` runs it. Targets (issue 13, one core): 6-DoF given
// trajectory <= 200 µs at 256 samples; 6-DoF optimize with two Cartesian waypoints <= 1 s median.
//
// Usage: bench_robot [--runs N] [--optimize-runs N] (defaults 2000 and 10).
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/optimal_spring.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

using namespace springtune;

namespace {

proto::Task Load(const std::string& name) {
  const std::string dir = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples";
  std::ifstream in(dir + "/" + name);
  std::stringstream text;
  text << in.rdbuf();
  std::string task = text.str();
  if (auto bad = proto::InlineUrdfFile(&task, dir)) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), bad->message.c_str());
    std::exit(1);
  }
  proto::ParsedTask parsed = proto::ParseTask(task);
  if (!parsed.ok()) {
    std::fprintf(stderr, "%s: %s\n", name.c_str(), parsed.error->message.c_str());
    std::exit(1);
  }
  return std::move(*parsed.task);
}

struct Stats {
  double median, p10, p90;
};

template <typename F>
Stats Time(int runs, int warmup, F&& f) {
  for (int r = 0; r < warmup; ++r) f();
  std::vector<double> us;
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    us.push_back(
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[us.size() / 10], us[us.size() * 9 / 10]};
}

double sink = 0.0;  // keeps the optimiser from discarding the work

}  // namespace

int main(int argc, char** argv) {
  int runs = 2000, optimize_runs = 10;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (std::strcmp(argv[i], "--runs") == 0) runs = std::max(1, std::atoi(argv[i + 1]));
    if (std::strcmp(argv[i], "--optimize-runs") == 0) {
      optimize_runs = std::max(1, std::atoi(argv[i + 1]));
    }
  }
  // As in bench_stiffness: a long-running worker keeps its heap; so does the benchmark.
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);

  std::printf("springtune on robots from URDF beside the planar arm, one thread\n\n");
  std::printf("stiffness-only solve at 256 samples (%d runs)\n", runs);
  std::printf("%-34s %6s %5s %11s %9s %9s\n", "task", "joints", "index", "median_us", "p10_us",
              "p90_us");
  // Each task for its own index, and the 6-DoF one for J2 too (JT adds its global sweep).
  const std::pair<const char*, const char*> stiffness_cases[] = {
      {"table2_sea_j2.json", nullptr},
      {"urdf_table2_sea_j2.json", nullptr},
      {"urdf_three_dof_fourier.json", nullptr},
      {"urdf_ur5_fourier.json", nullptr},
      {"urdf_ur5_fourier.json", "J2"}};
  for (const auto& [name, index] : stiffness_cases) {
    proto::Task task = Load(name);
    if (index != nullptr) task.index = CostIndex::kJ2;
    const Stats s = Time(runs, 20, [&] {
      const std::vector<JointSignals> signals =
          ComputeJointSignals(task.robot, task.actuation, task.trajectory, 256);
      for (int j = 0; j < task.robot.dof(); ++j) {
        sink += OptimalSpring(signals[j], task.actuation.type, task.actuation.joints[j], task.index)
                    .value;
      }
    });
    std::printf("%-34s %6d %5s %11.1f %9.1f %9.1f\n", name, task.robot.dof(), ToString(task.index),
                s.median, s.p10, s.p90);
  }

  std::printf("\nco-optimisation, as `springtune solve` runs it (%d runs)\n", optimize_runs);
  std::printf("%-34s %6s %10s %9s %9s %6s %6s %12s\n", "task", "joints", "median_ms", "p10_ms",
              "p90_ms", "iters", "harm", "status");
  for (const char* name :
       {"table3_sea_j2_optimize.json", "urdf_three_dof_optimize.json", "urdf_ur5_optimize.json"}) {
    const proto::Task task = Load(name);
    OptimizeResult last;
    const Stats s = Time(optimize_runs, 1, [&] {
      last = OptimizeTrajectory(task.robot, task.actuation, task.index, task.optimize_task,
                                task.optimize_options);
      sink += last.summary.objective;
    });
    std::printf("%-34s %6d %10.1f %9.1f %9.1f %6d %6d %12s\n", name, task.robot.dof(),
                s.median / 1000.0, s.p10 / 1000.0, s.p90 / 1000.0, last.summary.iterations,
                last.summary.harmonics, ToString(last.summary.status));
  }
  std::printf("(checksum %.6g)\n", sink);
  return 0;
}
