// Stiffness-only solve of the paper's Table II case (2-link SEA, q1 = 0.45 cos 4.5t + 1.5,
// q2 = 1.5 cos 4.5t + 0.1, K in [0.05, 0.82]) at 256 and 4096 samples for J2, J1 and JT.
// One solve = the kinematics on the grid, the load and its exact derivatives (Taylor-mode
// Newton–Euler), and the optimal spring of both joints with the optimised index's value
// (for JT: the global sweep and the polish on the spectrally accurate integral). Prints median,
// p10–p90 and ns per sample. Targets (issue 2, one core): J2 < 50 µs at 256 samples, JT < 0.5 ms.
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/indices.hpp"
#include "springtune/core/optimal_spring.hpp"

using namespace springtune;

namespace {

ArmModel PaperArm() {
  ArmModel arm;
  arm.links = {Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}, Link{0.10, 0.2, 0.05, 1.7e-4, 0.01}};
  return arm;
}

Actuation PaperActuation() {
  Actuation act;
  act.type = ActuatorType::kSea;
  for (int j = 0; j < 2; ++j) {
    JointActuator a;
    a.motor_inertia = 0.01;
    a.k_min = 0.05;
    a.k_max = 0.82;
    a.motor = MotorModel{3.69, 0.0184, 186.0, 0.0};
    act.joints.push_back(a);
  }
  return act;
}

FourierTrajectory TableII() {
  FourierTrajectory t;
  t.period = 2.0 * 3.14159265358979323846 / 4.5;
  t.offset = Eigen::Vector2d(1.5, 0.1);
  t.cos_coeff = Eigen::MatrixXd(2, 1);
  t.cos_coeff << 0.45, 1.5;
  t.sin_coeff = Eigen::MatrixXd::Zero(2, 1);
  return t;
}

double sink = 0.0;  // keeps the optimiser from discarding the work

double SolveOnce(const RobotModel& arm, const Actuation& act, const FourierTrajectory& traj,
                 CostIndex index, int samples) {
  const std::vector<JointSignals> signals = ComputeJointSignals(arm, act, traj, samples);
  double total = 0.0;
  for (int j = 0; j < 2; ++j) {
    total += OptimalSpring(signals[j], act.type, act.joints[j], index).value;
  }
  return total;
}

}  // namespace

int main() {
  // glibc hands freed blocks above 128 KiB back to the kernel and every solve at 4096 samples
  // then faults its buffers in again, which on this VM costs more than the arithmetic. A
  // long-running process (the daemon's workers) keeps its heap; so does the benchmark.
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  const RobotModel arm(PaperArm());  // converted once, as a task's robot is
  const Actuation act = PaperActuation();
  const FourierTrajectory traj = TableII();
  std::printf("springtune stiffness-only solve, paper Table II case (2-link SEA), one thread\n");
  std::printf("%-5s %8s %12s %12s %12s %12s\n", "index", "samples", "median_us", "p10_us", "p90_us",
              "ns/sample");
  for (CostIndex index : {CostIndex::kJ2, CostIndex::kJ1, CostIndex::kJT}) {
    for (int samples : {256, 4096}) {
      const int runs = samples <= 256 ? 2000 : 200;
      std::vector<double> us;
      for (int r = 0; r < 10; ++r) sink += SolveOnce(arm, act, traj, index, samples);  // warm-up
      for (int r = 0; r < runs; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        sink += SolveOnce(arm, act, traj, index, samples);
        const auto t1 = std::chrono::steady_clock::now();
        us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      std::sort(us.begin(), us.end());
      const double median = us[us.size() / 2];
      std::printf("%-5s %8d %12.1f %12.1f %12.1f %12.1f\n", ToString(index), samples, median,
                  us[us.size() / 10], us[us.size() * 9 / 10], 1000.0 * median / samples);
    }
  }
  std::printf("(checksum %.6g)\n", sink);
  return 0;
}
