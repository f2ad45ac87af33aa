// The two hot lines of the worker's protocol (worker_main.cpp has the whole of it), written by
// the worker and read by the daemon's pool without parsing what they carry (issue 17):
//
//   {"event":"progress","job":ID,"progress":{harmonics, infeasibility, iteration, objective}}
//   {"event":"succeeded","job":ID,"list":{savings_vs_rigid, stiffness},"result":{...}}
//
// The members are in sorted order, so each line is also what nlohmann::json prints for it. The
// daemon passes the progress object to the event streams and the result to the store as the
// text they are: parsing a result of ~80 KB and printing it again was most of the daemon's CPU
// per job, and a progress line per optimiser iteration cost a parse and a print each. The
// `list` object holds numbers only, so the first `,"result":` after it ends it.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "springtune/proto/list_fields.hpp"

namespace springtune::server {

std::string ProgressLine(const std::string& job, const nlohmann::json& progress);
// The result's list fields are read out here (proto::ListFieldsOf), where the result is a
// document, not text.
std::string SucceededLine(const std::string& job, const nlohmann::json& result);

struct SucceededText {
  std::string result;  // the result document, as the text the worker printed
  proto::ResultListFields list;
};

// Reads the lines of one job: both line prefixes are made once, when the job starts, not for
// every line the worker prints (a progress line per optimiser iteration).
class JobLineReader {
 public:
  explicit JobLineReader(const std::string& job);
  // The progress object's text, when `line` is this job's progress line.
  std::optional<std::string> Progress(const std::string& line) const;
  // When `line` is this job's succeeded line.
  std::optional<SucceededText> Succeeded(const std::string& line) const;

 private:
  std::string progress_prefix_;
  std::string succeeded_prefix_;
};

}  // namespace springtune::server
