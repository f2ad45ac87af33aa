// Shared by the simulated arm's tests: an example task solved in-process (proto::ParseTask +
// proto::SolveTask, the daemon's own path), and the simulated arm of its result.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "springtune/drivers/sim_arm_document.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::drivers::fixtures {

inline proto::Task LoadTask(const std::string& example) {
  const std::string path = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + example;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream text;
  text << in.rdbuf();
  proto::ParsedTask parsed = proto::ParseTask(text.str());
  EXPECT_TRUE(parsed.ok()) << example << ": " << (parsed.error ? parsed.error->message : "");
  return *parsed.task;
}

inline nlohmann::json SolveResult(const proto::Task& task) {
  proto::SolveOutcome outcome = proto::SolveTask(task);
  EXPECT_TRUE(outcome.result.has_value()) << (outcome.error ? outcome.error->message : "");
  return *outcome.result;
}

struct SolvedExample {
  proto::Task task;
  nlohmann::json result;
  SimSetup setup;
};

inline SolvedExample SolveExample(const std::string& example) {
  SolvedExample out{LoadTask(example), {}, {}};
  out.result = SolveResult(out.task);
  SimSetupOutcome setup = SimSetupFromResult(out.task, out.result);
  EXPECT_TRUE(setup.ok()) << setup.error;
  out.setup = *setup.setup;
  return out;
}

inline double RelativeDifference(double measured, double reference) {
  return std::fabs(measured - reference) / std::fabs(reference);
}

}  // namespace springtune::drivers::fixtures
