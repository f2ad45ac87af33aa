// The task document (contract.md "Task document", proto/README.md for every field) turned into
// core types. Parsing validates completely: a Task that comes out of ParseTask is one the core
// accepts, and anything else yields an Error naming the field by its JSON pointer. Unknown
// fields are errors (a typo must not silently fall back to a default). The parser never throws
// and never crashes, whatever the input: it is what stands between the network and the solver.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/robot_model.hpp"
#include "springtune/core/stiffness_solver.hpp"
#include "springtune/core/trajectory.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
#include "springtune/proto/error.hpp"

namespace springtune::proto {

// Limits of the task document (proto/README.md); exceeding a size limit is "too_large".
inline constexpr int kMaxLinks = 32;
inline constexpr int kMaxHarmonics = 200;
inline constexpr int kMaxCatalogue = 100;
inline constexpr int kMinSamples = 3;
inline constexpr int kMaxSamples = 1 << 20;
inline constexpr int kMaxNameLength = 200;  // Unicode code points
inline constexpr int kMinOutputSamples = 2;
inline constexpr int kMaxOutputSamples = 100000;
inline constexpr int kMaxSweepPoints = 10000;
inline constexpr int kMinIntegrationSamples = 16;
inline constexpr int kMaxIntegrationSamples = 1 << 20;
inline constexpr double kMinTolerance = 1e-14;
inline constexpr double kMaxTolerance = 1e-3;
// integration.time_limit, s: a given trajectory's springs have a time limit of their own.
inline constexpr double kDefaultIntegrationTimeLimit = 60.0;
inline constexpr int kMaxNestingDepth = 64;  // of the JSON text, to keep every walk shallow
// trajectory.optimize
inline constexpr int kMaxWaypoints = 100;
inline constexpr int kMaxOptimizeHarmonics = 50;
inline constexpr int kMinOptimizeSamples = 16;
inline constexpr int kMaxOptimizeSamples = 1 << 16;
inline constexpr int kMaxSolverIterations = 100000;
inline constexpr double kMinSolverTolerance = 1e-12;
inline constexpr double kMaxSolverTolerance = 1e-2;
inline constexpr double kMaxTimeLimit = 86400.0;  // s

struct Task {
  enum class Kind { kFourier, kSamples, kOptimize };

  std::string name;
  springtune::RobotModel robot;  // a planar arm, or a spatial chain from URDF
  springtune::Actuation actuation;
  springtune::CostIndex index = springtune::CostIndex::kJ2;
  Kind kind = Kind::kFourier;
  // The trajectory for kFourier and kSamples (samples are converted with FourierFromSamples);
  // empty for kOptimize (the optimiser chooses it).
  springtune::FourierTrajectory trajectory;
  int output_samples = 256;
  springtune::StiffnessOptions stiffness_options;
  // kOptimize only: the waypoints and limits, and how the optimiser runs (on_iteration is left
  // empty: the caller sets it).
  springtune::TrajectoryTask optimize_task;
  springtune::OptimizeOptions optimize_options;
  // What looks implausible or was ignored in the task (the result's "warnings").
  std::vector<std::string> warnings;
};

// Exactly one of the two is set.
struct ParsedTask {
  std::optional<Task> task;
  std::optional<Error> error;

  bool ok() const { return task.has_value(); }
};

// Parses JSON text; malformed text is "parse_error" with the byte offset in the message.
ParsedTask ParseTask(std::string_view text);

// Validates an already parsed document.
ParsedTask ParseTaskJson(const nlohmann::json& document);

const char* ToString(Task::Kind kind);

}  // namespace springtune::proto
