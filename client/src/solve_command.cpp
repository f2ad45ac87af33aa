// The solve command (solve_command.hpp): parse, (optimise the trajectory,) solve the springs,
// time, print.
#include "solve_command.hpp"

#include <cerrno>
#include <chrono>
#include <cstring>
#include <exception>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/core/trajectory_optimizer.hpp"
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

double MillisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

int SolveFourier(const proto::Task& task, std::ostream& out) {
  const auto start = std::chrono::steady_clock::now();
  const StiffnessSolution solution =
      SolveStiffness(task.arm, task.actuation, task.index, task.trajectory, task.stiffness_options);
  const TrajectorySamples samples = SampleSolution(task.arm, task.actuation, task.trajectory,
                                                   solution.springs, task.output_samples);
  Print(out, proto::ResultDocument(task, solution, samples, MillisecondsSince(start)));
  return kExitOk;
}

// The trajectory first, then its springs (and the best sinusoid's, for the comparison).
int SolveOptimize(const proto::Task& task, std::ostream& out, std::ostream& err,
                  const SolveFlags& flags) {
  const auto start = std::chrono::steady_clock::now();
  OptimizeOptions options = task.optimize_options;
  if (flags.progress) {
    options.on_iteration = [&err](const IterationInfo& info) {
      err << "harmonics " << info.harmonics << " iter " << info.iteration << " objective "
          << info.objective << " infeasibility " << info.infeasibility << '\n';
      err.flush();
      return true;
    };
  }
  const OptimizeResult result =
      OptimizeTrajectory(task.arm, task.actuation, task.index, task.optimize_task, options);
  if (!result.summary.usable()) {
    const proto::Error error = proto::OptimizeError(task, result.summary);
    // An infeasible task is the task's fault (exit 2), anything else the solver's.
    return Report(err, error.code == "infeasible" ? kExitInvalid : kExitSolverFailed, error);
  }
  const StiffnessSolution solution = SolveStiffness(task.arm, task.actuation, task.index,
                                                    result.trajectory, task.stiffness_options);
  std::optional<StiffnessSolution> sinusoid;
  if (result.has_sinusoid) {
    sinusoid = SolveStiffness(task.arm, task.actuation, task.index, result.sinusoid,
                              task.stiffness_options);
  }
  const TrajectorySamples samples = SampleSolution(task.arm, task.actuation, result.trajectory,
                                                   solution.springs, task.output_samples);
  const proto::OptimizeOutcome outcome{&result, sinusoid ? &*sinusoid : nullptr};
  Print(out, proto::ResultDocument(task, solution, samples, MillisecondsSince(start), outcome));
  return kExitOk;
}

}  // namespace

int RunSolve(const std::string& source, std::FILE* input, std::ostream& out, std::ostream& err,
             const SolveFlags& flags) {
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

  try {
    if (task.kind == proto::Task::Kind::kOptimize) return SolveOptimize(task, out, err, flags);
    return SolveFourier(task, out);
  } catch (const std::exception& e) {
    return Report(err, kExitSolverFailed, {"solver_failed", e.what(), ""});
  } catch (...) {
    return Report(err, kExitSolverFailed, {"solver_failed", "the solver failed", ""});
  }
}

}  // namespace springtune::client
