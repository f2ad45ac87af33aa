// ParseTask must answer every input with a task or an error, never an exception or a crash:
// every prefix of a valid document, random byte edits of it, absurd nesting and structures of
// the wrong shape.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <set>
#include <string>

#include "springtune/proto/task.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
using testing::CartesianTask;
using testing::ContractTask;
using testing::kContractExample;
using testing::OptimizeTask;
using testing::SamplesTask;
using testing::ThreeLinkTask;

const std::set<std::string>& KnownCodes() {
  static const std::set<std::string> codes = {"parse_error",   "type_error",    "unknown_field",
                                              "missing_field", "invalid_value", "mismatch",
                                              "too_large",     "out_of_range",  "unsupported"};
  return codes;
}

// Exactly one of task and error, and an error is one the documentation lists.
void ExpectAnswer(const std::string& text) {
  ParsedTask parsed;
  ASSERT_NO_THROW(parsed = ParseTask(text));
  ASSERT_NE(parsed.task.has_value(), parsed.error.has_value());
  if (parsed.error) {
    EXPECT_EQ(KnownCodes().count(parsed.error->code), 1u) << parsed.error->code;
    EXPECT_FALSE(parsed.error->message.empty());
    EXPECT_NO_THROW(ErrorDocument(*parsed.error).dump());
  }
}

TEST(TaskRobustnessTest, EveryPrefixOfTheExample) {
  const std::string text = kContractExample;
  for (std::size_t n = 0; n < text.size(); ++n) ExpectAnswer(text.substr(0, n));
}

TEST(TaskRobustnessTest, RandomByteEdits) {
  const std::string base = SamplesTask(8).dump();
  std::mt19937 rng(12345);
  std::uniform_int_distribution<int> byte(0, 255);
  const std::string tokens[] = {"1e999", "-", "[", "{", "]", "}", "\"", ",", "null", "0", "-1"};
  std::uniform_int_distribution<std::size_t> token(0, std::size(tokens) - 1);
  for (int i = 0; i < 3000; ++i) {
    std::string text = base;
    const int edits = 1 + i % 3;
    for (int e = 0; e < edits && !text.empty(); ++e) {
      // A position in the text as it is now (an edit before this one may have made it shorter
      // or longer), never one drawn for another text: that wrote past the string's end.
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng);
      switch (rng() % 3) {
        case 0:
          text[at] = static_cast<char>(byte(rng));
          break;
        case 1:
          text.erase(at, 1 + rng() % 8);
          break;
        default:
          text.insert(at, tokens[token(rng)]);
          break;
      }
    }
    ExpectAnswer(text);
  }
}

TEST(TaskRobustnessTest, EveryFieldReplacedByEveryKindOfValue) {
  const json values[] = {
      nullptr,       true, -1, 0, 2.5, "x", json::array(), json::object(), json::array({1, 2, 3}),
      json{{"a", 1}}};
  const json base = SamplesTask(8);
  const json flat = base.flatten();
  for (const auto& item : flat.items()) {
    const json::json_pointer pointer(item.key());
    for (const json& v : values) {
      json edited = base;
      edited[pointer] = v;
      ExpectAnswer(edited.dump());
    }
  }
}

TEST(TaskRobustnessTest, EveryOptimizeFieldReplacedByEveryKindOfValue) {
  const json values[] = {
      nullptr,       true, -1, 0, 2.5, "x", json::array(), json::object(), json::array({1, 2, 3}),
      json{{"a", 1}}};
  for (json base : {OptimizeTask(), CartesianTask(), ThreeLinkTask()}) {
    base["trajectory"]["optimize"]["joint_limits"] =
        json::array({{{"min", -3}, {"max", 3}}, {{"min", -3}, {"max", 3}}});
    if (base["robot"]["links"].size() == 3) {
      base["trajectory"]["optimize"]["joint_limits"].push_back({{"min", -3}, {"max", 3}});
    }
    base["trajectory"]["optimize"]["torque_limit"] = json::array();
    for (std::size_t j = 0; j < base["robot"]["links"].size(); ++j) {
      base["trajectory"]["optimize"]["torque_limit"].push_back(1.0);
    }
    base["trajectory"]["optimize"]["solver"] = {{"max_iterations", 10}, {"tolerance", 1e-6}};
    const json flat = base["trajectory"].flatten();
    for (const auto& item : flat.items()) {
      const json::json_pointer pointer("/trajectory" + item.key());
      for (const json& v : values) {
        json edited = base;
        edited[pointer] = v;
        ExpectAnswer(edited.dump());
      }
    }
  }
}

TEST(TaskRobustnessTest, EveryPrefixOfAnOptimizeTask) {
  const std::string text = CartesianTask().dump();
  for (std::size_t n = 0; n < text.size(); ++n) ExpectAnswer(text.substr(0, n));
}

TEST(TaskRobustnessTest, DeepNestingIsRefusedNotRecursed) {
  for (const int depth : {kMaxNestingDepth, kMaxNestingDepth + 1, 100000, 1000000}) {
    const std::string text = "{\"trajectory\": {\"optimize\": {\"x\": " + std::string(depth, '[') +
                             std::string(depth, ']') + "}}}";
    ExpectAnswer(text);
    const ParsedTask parsed = ParseTask(text);
    ASSERT_TRUE(parsed.error);
    if (depth > kMaxNestingDepth) {
      EXPECT_EQ(parsed.error->code, "too_large");
      EXPECT_EQ(parsed.error->path.rfind("/trajectory/optimize/x/0/0", 0), 0u)
          << parsed.error->path;
    }
  }
  // Unclosed, too: the parser must stop at the limit, not at the end of memory.
  ExpectAnswer(std::string(2000000, '['));
}

TEST(TaskRobustnessTest, DeepDocumentBuiltInMemoryIsRefused) {
  json deep = json::array();
  for (int i = 0; i < 200; ++i) deep = json::array({std::move(deep)});
  json task = ContractTask();
  task["trajectory"] = {{"optimize", {{"x", std::move(deep)}}}};
  const ParsedTask parsed = ParseTaskJson(task);
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->code, "too_large");
  EXPECT_EQ(parsed.error->path, "/trajectory/optimize");
}

TEST(TaskRobustnessTest, ControlCharactersAndBadUtf8InKeys) {
  json task = ContractTask();
  task["robot"]["\x01\n\"key"] = 1;
  const ParsedTask parsed = ParseTask(task.dump());
  ASSERT_TRUE(parsed.error);
  EXPECT_EQ(parsed.error->code, "unknown_field");
  EXPECT_NO_THROW(ErrorDocument(*parsed.error).dump());

  json bad = ContractTask();
  bad["robot"][std::string("\xC3\x28", 2)] = 1;  // ill-formed UTF-8, only possible in memory
  const ParsedTask parsed_bad = ParseTaskJson(bad);
  ASSERT_TRUE(parsed_bad.error);
  EXPECT_NO_THROW(ErrorDocument(*parsed_bad.error).dump());
}

}  // namespace
}  // namespace springtune::proto
