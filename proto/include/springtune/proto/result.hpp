// The result document (contract.md "Result document", every field in proto/README.md) built
// from the stiffness solution and the sampled trajectory. Numbers that are not finite (an
// unbounded or rigid stiffness, JT without motor data) become null: the document is always
// valid JSON, and null reads as "not applicable / unbounded" everywhere in it.
#pragma once

#include <nlohmann/json.hpp>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {

// The whole result of a stiffness task; solve_time_ms goes to solver.time_ms.
nlohmann::json ResultDocument(const Task& task, const springtune::StiffnessSolution& solution,
                              const springtune::TrajectorySamples& samples, double solve_time_ms);

// Pieces of the document, shared with the daemon's progress reports.
nlohmann::json NumberOrNull(double value);
nlohmann::json IndicesDocument(const springtune::IndexSet& indices);

}  // namespace springtune::proto
