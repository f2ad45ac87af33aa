// What the CLI prints for people and for other programs (issue 15): the documents as JSON
// (`--format json`, for scripts: the default when standard output is not a terminal), a summary
// for people (`--format summary`, the default on a terminal), and the samples as CSV
// (`--format csv`, for MATLAB, a spreadsheet or a robot controller). Pure functions of the
// documents, so that the tests parse what they print.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace springtune::client {

enum class OutputFormat { kJson, kSummary, kCsv };

// "json" | "summary" | "csv"; nullopt otherwise.
std::optional<OutputFormat> ParseOutputFormat(std::string_view name);

// A result document: solver status, springs per joint (flagged "on K_min" / "on K_max" where
// the optimum equals the comparison's stiffness_min or stiffness_max entry), indices, savings,
// the comparison as an aligned table, the warnings.
std::string ResultSummary(const nlohmann::json& result);

// The result's trajectory samples: a header `t,q1..qn,qd1..qdn,qdd1..qddn,theta1..thetan,
// tau1..taun` (for a URDF robot the joint names in place of the numbers: `q_shoulder,...`),
// then one row per sample, numbers at full precision (%.17g).
std::string TrajectoryCsv(const nlohmann::json& result);

// A page of GET /v1/jobs as a table: id, status (failed and time-limited jobs marked), created
// (local time), index, actuator, trajectory, savings, name.
std::string JobListSummary(const nlohmann::json& page);
std::string JobListCsv(const nlohmann::json& page);

// An execution document: status, driver, springs, measured against predicted per index.
std::string ExecutionSummary(const nlohmann::json& execution);
std::string ExecutionCsv(const nlohmann::json& execution);

// GET /v1/executions/{eid}/telemetry: `t,q1..,theta1..,current1..` and, where the arm sent
// them, `q_d1..,theta_d1..,tau_d1..,tau1..`.
std::string TelemetryCsv(const nlohmann::json& telemetry);
std::string TelemetrySummary(const nlohmann::json& telemetry);

// Unix ms as local time "2026-01-31 14:05:09".
std::string LocalTime(long long unix_ms);

// The closest of `known` to `word` by edit distance, when it is close enough to be a typo.
std::optional<std::string> DidYouMean(const std::string& word,
                                      const std::vector<std::string>& known);

}  // namespace springtune::client
