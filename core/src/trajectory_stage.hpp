// One stage of the harmonic continuation (harmonic_continuation.hpp): the problem with H
// harmonics on a grid, its waypoint equalities eliminated (and, for a task and robot with a
// half-wave symmetry, the symmetric trajectories only), solved from a warm start with the
// Newton method inside the limits and Ipopt where a limit binds (trajectory_nlp.hpp).
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cooptimization_objective.hpp"
#include "ipopt_adapter.hpp"
#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
#include "trajectory_nlp.hpp"

namespace springtune::internal {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The grid of the objective and the limits with H harmonics: the task's, or 16 samples per
// harmonic (at least 64), the grid the reported optimum is converged on.
int GridSamples(const OptimizeOptions& options, int harmonics);

// The grid of the search, before the final stage is polished on GridSamples: 4 samples per
// harmonic (at least 32) resolve τ² (twice the trajectory's band) at a quarter of the cost
// (measured on Table III at 7 harmonics: the optimum of 32 samples is that of 256 to 1e-12).
// JT's kink at zero power is not band-limited: its search keeps the converged grid (measured
// on the JT high-gear example: the 32-sample optimum of 7 harmonics is 1.1 % off on 128).
int SearchSamples(const OptimizeOptions& options, CostIndex index, int harmonics);

// The outcome of one stage: the trajectory the continuation goes on from.
struct Stage {
  OptimizeStatus status = OptimizeStatus::kFailed;
  std::string message;
  FourierTrajectory trajectory;
  double objective = kInfinity;
  double violation = kInfinity;
  int iterations = 0;
  bool usable = false;
};

// The stages of one optimisation: the task, the waypoints and the options it was given, the
// half-wave symmetry found once, and the iteration history numbered across the stages.
class StageSolver {
 public:
  using Clock = std::chrono::steady_clock;

  StageSolver(const RobotModel& arm, const Actuation& act, CostIndex index,
              const TrajectoryTask& task, std::vector<Waypoint> wps, const OptimizeOptions& options,
              Clock::time_point deadline)
      : arm_(arm),
        act_(act),
        index_(index),
        task_(task),
        wps_(std::move(wps)),
        options_(options),
        deadline_(deadline),
        centre_(HalfWaveCentre()) {}

  bool half_wave() const { return centre_.has_value(); }

  // The problem with H harmonics on its grid, the waypoint equalities A x = b eliminated:
  // x = x0 + Z y for every y.
  struct Reduced {
    CoOptimizationObjective obj;
    Eigen::MatrixXd A, Z;
    Eigen::VectorXd b, x0;
    std::string infeasible;  // set when no x meets A x = b
  };

  Reduced Reduce(int H, int samples) const;

  // The centre c of a half-wave symmetry, q(t + T/2) = 2c − q(t), that the task and the robot
  // share, if they do: the waypoints come in pairs half a period apart, mirrored about c (the
  // rests too), the joint limits are symmetric about c, and the objective of a trajectory
  // equals that of its mirror image (tried on two trajectories: a horizontal arm is symmetric
  // about c2 = 0, a vertical one about c = (π/2, 0), a PEA and JT alike). Then the optimum the
  // continuation reaches from the (symmetric) sinusoid is symmetric too — the gradient has no
  // antisymmetric part at a symmetric point — and the optimiser searches the symmetric
  // trajectories only: the offset fixed, no even harmonic, half the grid (Table III: the
  // pairs 1 = 2, 3 = 4, … of the objective by harmonic count).
  std::optional<Eigen::VectorXd> HalfWaveCentre() const;

  // Whether the search grid already resolves the objective at a stage's optimum: its value on
  // the converged grid agrees to 1e-9 (then the two objectives are one near it, and the
  // optimum is that of the converged grid; Table III's is, to the last digits). *fine gets
  // that value. Tasks with joint or motor limits are always polished: those are met on the
  // grid, and the converged one has samples the search did not see.
  bool SearchGridResolves(int H, const Stage& stage, double* fine) const;

  // J1 and J2 have a Gauss–Newton model: the harmonic continuation asks it what the next
  // count can gain.
  bool has_gain_model() const { return index_ != CostIndex::kJT; }

  // The decrease the Gauss–Newton model predicts for H harmonics from `at` (padded with
  // zeros): ½ gᵀ G⁻¹ g in the free directions. Constraints are left out (the prediction is
  // optimistic where they bind). NaN without a model.
  // The reduced problem is kept for the stage that follows (Run), which would build it again.
  double PredictedGain(int H, const FourierTrajectory& at);

  // One solve of the reduced problem from y0: Newton kept inside the limits, where none binds
  // its optimum is the optimum; where one binds (Newton stops at the boundary) Ipopt
  // finishes from there. Iterations go to the history numbered on from earlier stages.
  NlpOutcome Solve(const Reduced& reduced, CoOptimizationNlp& nlp, const Eigen::VectorXd& y0, int H,
                   bool polish, double tolerance_factor = 1.0);

  // Optimise with H harmonics on a grid of `samples`, from `start` (or the least-squares point
  // of the waypoints); polish: the search's optimum again on the converged grid.
  Stage Run(int H, const FourierTrajectory* start, int samples, bool polish = false);

  // Without a warm start, Cartesian waypoints would start from q = 0, far from every one of
  // them (measured on the UR5 example: 740 iterations, 234 s, at the iteration limit). Seed
  // instead with the trajectory nearest (least squares, within the linear equalities) to a
  // configuration that reaches each point: damped least-squares inverse kinematics from the
  // middle of the joint limits. The point stays an equality of the NLP, so a redundant arm
  // still chooses its own configuration there.
  Eigen::VectorXd CartesianSeed(const CoOptimizationObjective& obj, const Eigen::VectorXd& x0,
                                const Eigen::MatrixXd& Z) const;

  int total_iterations_ = 0;
  double scaling_power_ = 2.0;
  int stage_iterations_ = 0;  // history entries of the current stage so far
  std::vector<IterationInfo> history_;

 private:
  const RobotModel& arm_;
  const Actuation& act_;
  CostIndex index_;
  const TrajectoryTask& task_;
  std::vector<Waypoint> wps_;
  const OptimizeOptions& options_;
  Clock::time_point deadline_;
  std::optional<Eigen::VectorXd> centre_;  // of the half-wave symmetry, when there is one
  std::optional<Reduced> predicted_;       // PredictedGain's problem, for the next Run
  std::pair<int, int> predicted_key_;      // its (harmonics, samples)
  double epsilon_ = 0.0;
};

}  // namespace springtune::internal
