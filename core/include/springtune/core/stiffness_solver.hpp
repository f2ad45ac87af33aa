// The stiffness-only problem of a given trajectory (paper §IV): per joint the optimal spring
// for the chosen index, the comparison the lab reads (optimal, rigid, K_min, K_max, the best
// spring of the lab's catalogue — paper Table II) and the index as a function of K on a log grid
// (paper Fig. 3). The integration grid is doubled until every reported index changes by less
// than the tolerance (relative), so the figures are converged, not merely computed.
#pragma once

#include <string>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune {

struct StiffnessOptions {
  int integration_samples = 0;       // 0: choose automatically (doubling until converged)
  int min_integration_samples = 64;  // where the doubling starts
  int max_integration_samples = 1 << 16;
  double convergence_tolerance = 1e-10;  // relative change of every index between M and 2M
  int sweep_points = 64;                 // points of the J(K) log grid per joint (0: none)
  // Wall time of the automatic doubling, s; 0: none. A grid that would not end within it (with
  // its sweep, predicted from the last grid's cost) is not started: the last grid solved is the
  // answer (converged false, timed_out true). A trajectory whose integrals do not converge
  // (angles of hundreds of rad) must not hold a caller for minutes.
  double time_limit_s = 0.0;

  // Empty when valid, else what is wrong.
  std::string Validate() const;
};

struct ComparisonEntry {
  std::string label;  // optimal | rigid | stiffness_min | stiffness_max | catalogue
  std::vector<SpringSetting> springs;
  std::vector<IndexSet> per_joint;
  IndexSet total;
};

// Index values of one joint along a log grid of stiffness over its bounds (for a PEA, each
// point with its best preload).
struct StiffnessSweep {
  std::vector<double> stiffness;
  std::vector<double> preload;  // PEA only
  std::vector<IndexSet> values;
};

struct StiffnessSolution {
  std::vector<SpringSetting> springs;  // the optimum, per joint
  std::vector<IndexSet> per_joint;
  IndexSet indices;               // of the whole arm at the optimum
  double savings_vs_rigid = 0.0;  // 1 − J(optimal) / J(rigid) for the optimised index
  std::vector<ComparisonEntry> comparison;
  std::vector<StiffnessSweep> sweeps;
  int integration_samples = 0;
  double relative_change = 0.0;  // of the indices at the last doubling (0 if fixed)
  bool converged = true;
  bool timed_out = false;  // the doubling stopped at StiffnessOptions::time_limit_s
};

// Throws std::invalid_argument when the inputs disagree (joint counts, invalid model, JT
// without motors): the caller validates user input before, this is the last line.
StiffnessSolution SolveStiffness(const RobotModel& arm, const Actuation& actuation, CostIndex index,
                                 const FourierTrajectory& trajectory,
                                 const StiffnessOptions& options = {});

// Evaluate every configuration for one sample count (no doubling).
StiffnessSolution SolveStiffnessAt(const RobotModel& arm, const Actuation& actuation,
                                   CostIndex index, const FourierTrajectory& trajectory,
                                   int samples, int sweep_points);

// Uniform samples of one period of the solution (result document's `trajectory`).
struct TrajectorySamples {
  double period = 0.0;
  Eigen::VectorXd t;
  Eigen::MatrixXd q, dq, ddq, theta, tau, omega;  // joints × N
};

TrajectorySamples SampleSolution(const RobotModel& arm, const Actuation& actuation,
                                 const FourierTrajectory& trajectory,
                                 const std::vector<SpringSetting>& springs, int samples);

}  // namespace springtune
