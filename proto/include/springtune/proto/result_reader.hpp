// The result document read back (issue 19): the one reading of a stored result that the
// dispatch of a job, the simulated arm and the job list share, beside ResultDocument that
// writes it. The members it holds are typed, checked for type and shape (per-joint arrays have
// one entry per joint of joint_names, sample rows agree in length), and an Error names the
// member to blame by its JSON pointer within the result ("/trajectory/theta/1"), as the task
// parser does within the task. Members it does not hold
// (per_joint, stiffness_sweep, solver, ...) are not checked: they are only shown, never
// computed with. Never throws.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "springtune/core/model.hpp"
#include "springtune/core/trajectory.hpp"
#include "springtune/proto/error.hpp"

namespace springtune::proto {

// {"J1", "J2", "JT"}: nullopt where the document has null (not computed, or not finite).
struct ResultIndices {
  std::optional<double> J1, J2, JT;
};

// One period of the sampled trajectory, joint-major [joint][sample].
struct ResultTrajectory {
  double period = 0.0;                     // s, > 0
  std::vector<std::vector<double>> theta;  // motor angle θ, rad
  std::vector<std::vector<double>> q;      // link angle q, rad
  std::vector<std::vector<double>> tau;    // motor torque τ, N·m

  std::size_t samples() const { return q.empty() ? 0 : q.front().size(); }
};

// A `comparison` entry's springs ("optimal", "rigid", "stiffness_min", ..., "sinusoid").
struct ResultSprings {
  std::string label;
  std::vector<std::optional<double>> stiffness;  // per joint, N·m/rad; nullopt where null
  std::vector<std::optional<double>> preload;    // per joint, rad; empty where absent (a SEA)
};

struct ResultView {
  springtune::ActuatorType actuator = springtune::ActuatorType::kSea;  // kSea or kPea
  std::vector<std::string> joint_names;  // one per joint: the count of every per-joint array
  ResultTrajectory trajectory;
  // Per joint, N·m/rad; nullopt where the document has null: a rigid joint (a SEA's optimum at
  // K -> infinity) or an unbounded one.
  std::vector<std::optional<double>> stiffness;
  // Per joint, rad (nullopt where null); empty where the document has null, as a SEA's has.
  std::vector<std::optional<double>> preload;
  ResultIndices indices;
  std::optional<double> savings_vs_rigid;  // null: not applicable
  std::vector<ResultSprings> comparison;
  int integration_samples = 0;  // the grid the indices were integrated on, >= 1
  // An optimize task's trajectory (`fourier`); nullopt for other tasks, whose result has none.
  std::optional<springtune::FourierTrajectory> fourier;

  int joints() const { return static_cast<int>(joint_names.size()); }
};

// Exactly one of the two is set.
struct ParsedResult {
  std::optional<ResultView> result;
  std::optional<Error> error;

  bool ok() const { return result.has_value(); }
};

// Reads a result document (ResultDocument's). "missing_field", "type_error", "mismatch",
// "invalid_value" or "too_large" at the member's pointer otherwise.
ParsedResult ReadResult(const nlohmann::json& document);

// The indices as the result document writes them, nulls kept.
nlohmann::json IndicesJson(const ResultIndices& indices);

}  // namespace springtune::proto
