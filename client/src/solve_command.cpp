// The solve command (solve_command.hpp): read, parse, solve (proto/solve.hpp), print.
#include "solve_command.hpp"

#include <cerrno>
#include <cstring>
#include <exception>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "progress_display.hpp"
#include "springtune/proto/error.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;

void Print(std::ostream& os, const json& doc) {
  // replace: a document must always print, even around text that is not UTF-8.
  os << doc.dump(2, ' ', false, json::error_handler_t::replace) << '\n';
  os.flush();
}

int Report(std::ostream& err, int exit_code, const proto::Error& error) {
  Print(err, proto::ErrorDocument(error));
  return exit_code;
}

// The whole content of a stream; nullopt with *why set when it cannot be read.
std::optional<std::string> ReadAll(std::FILE* file, std::string* why) {
  std::string text;
  char buffer[1 << 16];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) text.append(buffer, n);
  if (std::ferror(file)) {
    *why = std::strerror(errno);
    return std::nullopt;
  }
  return text;
}

}  // namespace

std::optional<std::string> ReadTaskText(const std::string& source, std::FILE* input,
                                        proto::Error* error) {
  std::string reason;
  std::optional<std::string> text;
  if (source == "-") {
    text = ReadAll(input, &reason);
  } else {
    std::FILE* file = std::fopen(source.c_str(), "rb");
    if (file == nullptr) {
      reason = std::strerror(errno);
    } else {
      text = ReadAll(file, &reason);
      std::fclose(file);
    }
  }
  if (!text) {
    const std::string name = source == "-" ? std::string("standard input") : source;
    *error = {"io_error", "cannot read " + name + ": " + reason, ""};
    return text;
  }
  const std::size_t slash = source.rfind('/');
  const std::string folder =
      source == "-" || slash == std::string::npos ? "" : source.substr(0, slash == 0 ? 1 : slash);
  if (std::optional<proto::Error> bad = proto::InlineUrdfFile(&*text, folder)) {
    *error = std::move(*bad);
    return std::nullopt;
  }
  return text;
}

int RunSolve(const std::string& source, std::FILE* input, std::ostream& out, std::ostream& err,
             const SolveFlags& flags) {
  proto::Error error;
  const std::optional<std::string> text = ReadTaskText(source, input, &error);
  if (!text) return Report(err, kExitInvalid, error);

  proto::ParsedTask parsed = proto::ParseTask(*text);
  if (!parsed.ok()) return Report(err, kExitInvalid, *parsed.error);
  const proto::Task& task = *parsed.task;

  std::function<bool(const IterationInfo&)> progress;
  if (flags.progress) {
    progress = [&err](const IterationInfo& info) {
      // The line of a daemon's progress event, so that one format reads both.
      const nlohmann::json event = {{"harmonics", info.harmonics},
                                    {"iteration", info.iteration},
                                    {"objective", info.objective},
                                    {"infeasibility", info.infeasibility}};
      err << PlainEventLine("progress", event) << '\n';
      err.flush();
      return true;
    };
  }
  const proto::SolveOutcome outcome = proto::SolveTask(task, progress);
  if (outcome.error) {
    // An infeasible task is the task's fault (exit 2), anything else the solver's.
    return Report(err, outcome.task_at_fault ? kExitInvalid : kExitSolverFailed, *outcome.error);
  }
  switch (flags.format.value_or(OutputFormat::kJson)) {
    case OutputFormat::kSummary:
      out << ResultSummary(*outcome.result);
      break;
    case OutputFormat::kCsv:
      out << TrajectoryCsv(*outcome.result);
      break;
    case OutputFormat::kJson:
      Print(out, *outcome.result);
      break;
  }
  out.flush();
  return kExitOk;
}

}  // namespace springtune::client
