// The solve command (solve_command.hpp): parse, solve, time, print.
#include "solve_command.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/error.hpp"
#include "springtune/proto/result.hpp"
#include "springtune/proto/task.hpp"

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

int RunSolve(const std::string& source, std::FILE* input, std::ostream& out, std::ostream& err) {
  std::string why;
  std::optional<std::string> text;
  if (source == "-") {
    text = ReadAll(input, &why);
  } else {
    std::FILE* file = std::fopen(source.c_str(), "rb");
    if (file == nullptr) {
      why = std::strerror(errno);
    } else {
      text = ReadAll(file, &why);
      std::fclose(file);
    }
  }
  if (!text) {
    const std::string name = source == "-" ? std::string("standard input") : source;
    return Report(err, kExitInvalid, {"io_error", "cannot read " + name + ": " + why, ""});
  }

  proto::ParsedTask parsed = proto::ParseTask(*text);
  if (!parsed.ok()) return Report(err, kExitInvalid, *parsed.error);
  const proto::Task& task = *parsed.task;
  if (task.kind == proto::Task::Kind::kOptimize) {
    return Report(err, kExitInvalid,
                  {"unsupported",
                   "/trajectory/optimize: trajectory optimisation is not supported by this "
                   "version of springtune solve; give the trajectory as \"fourier\" or \"samples\"",
                   "/trajectory/optimize"});
  }

  try {
    const auto start = std::chrono::steady_clock::now();
    const StiffnessSolution solution = SolveStiffness(task.arm, task.actuation, task.index,
                                                      task.trajectory, task.stiffness_options);
    const TrajectorySamples samples = SampleSolution(task.arm, task.actuation, task.trajectory,
                                                     solution.springs, task.output_samples);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    Print(out, proto::ResultDocument(task, solution, samples, ms));
    return kExitOk;
  } catch (const std::exception& e) {
    return Report(err, kExitSolverFailed, {"solver_failed", e.what(), ""});
  } catch (...) {
    return Report(err, kExitSolverFailed, {"solver_failed", "the solver failed", ""});
  }
}

}  // namespace springtune::client
