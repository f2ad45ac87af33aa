// The members of a job's documents that a job list shows (GET /v1/jobs, the dashboard's list),
// read out where the documents themselves are read: the task's from the parsed task at submit,
// the result's from the result document where it is made (the worker). The job stores keep them
// as columns, so that a list never parses a stored document and the stores never parse at all
// (issue 17: json_valid and json_extract over an ~80 KB result took ~0.5 ms of every finish;
// issue 19: one reading of each document, in proto). A renamed field breaks here, in one place,
// under list_fields_test.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "springtune/proto/result_reader.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {

struct TaskListFields {
  std::string name;        // the task's name; empty when it has none
  std::string index;       // "J1", "J2" or "JT"
  std::string actuator;    // "sea" or "pea"
  std::string trajectory;  // "fourier", "samples" or "optimize"
};

struct ResultListFields {
  std::optional<double> savings_vs_rigid;  // null in the result (not applicable): none
  std::string stiffness;                   // the result's stiffness array as JSON text
};

TaskListFields ListFieldsOf(const Task& task);

ResultListFields ListFieldsOf(const ResultView& result);

// Of a result document (ResultDocument), read with ReadResult. Throws std::invalid_argument with
// the reader's message ("/savings_vs_rigid: required field ...") when the document does not read
// as a result: a list of silently empty columns is what a renamed member made before.
ResultListFields ListFieldsOf(const nlohmann::json& result);

// As a small JSON object {"savings_vs_rigid", "stiffness"} and back: how the worker hands them
// to the daemon beside the result text. FromJson throws std::invalid_argument naming the member
// when the object is not one ToJson made.
nlohmann::json ToJson(const ResultListFields& fields);
ResultListFields ResultListFieldsFromJson(const nlohmann::json& object);

}  // namespace springtune::proto
