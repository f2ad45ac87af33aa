// The job list's fields of the task and result documents (list_fields.hpp), read from the
// parsed task and the result as they are made: each equals the member the contract names in
// the document's own text, for every example (a renamed field fails here), and the worker's
// JSON form round-trips and refuses what it did not make.
#include "springtune/proto/list_fields.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(ListFieldsTest, TheTasksFieldsAreItsMembers) {
  int examples = 0;
  for (const char* name :
       {"table2_sea_j1.json", "table2_sea_j2.json", "pea_vertical.json", "samples_measured.json",
        "table3_sea_j2_optimize.json", "three_link_optimize.json"}) {
    const std::string path = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name;
    const json doc = json::parse(Read(path));
    const ParsedTask parsed = ParseTask(Read(path));
    ASSERT_TRUE(parsed.ok()) << name;
    const TaskListFields f = ListFieldsOf(*parsed.task);
    EXPECT_EQ(f.name, doc.value("name", "")) << name;
    EXPECT_EQ(f.index, doc["index"]) << name;
    EXPECT_EQ(f.actuator, doc["actuator"]["type"]) << name;
    ASSERT_EQ(doc["trajectory"].size(), 1u) << name;
    EXPECT_EQ(f.trajectory, doc["trajectory"].begin().key()) << name;
    ++examples;
  }
  EXPECT_EQ(examples, 6);
}

TEST(ListFieldsTest, TheResultsFieldsAreItsMembers) {
  const ParsedTask parsed =
      ParseTask(Read(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j2.json"));
  ASSERT_TRUE(parsed.ok());
  const auto solved = SolveTask(*parsed.task, nullptr);
  ASSERT_TRUE(solved.result);
  const ResultListFields f = ListFieldsOf(*solved.result);
  ASSERT_TRUE(f.savings_vs_rigid);
  EXPECT_EQ(*f.savings_vs_rigid, (*solved.result)["savings_vs_rigid"].get<double>());
  EXPECT_EQ(json::parse(f.stiffness), (*solved.result)["stiffness"]);
  // Null (an unbounded saving) is no saving.
  json unbounded = *solved.result;
  unbounded["savings_vs_rigid"] = nullptr;
  EXPECT_FALSE(ListFieldsOf(unbounded).savings_vs_rigid);
}

// A renamed member of either document is an error naming it, not a list of empty columns.
TEST(ListFieldsTest, ARenamedMemberIsAnErrorNamingIt) {
  const std::string path = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j2.json";
  json task = json::parse(Read(path));
  task["cost_index"] = task["index"];
  task.erase("index");
  const ParsedTask renamed_task = ParseTaskJson(task);
  ASSERT_FALSE(renamed_task.ok());
  EXPECT_EQ(renamed_task.error->path, "/cost_index") << renamed_task.error->message;

  const ParsedTask parsed = ParseTask(Read(path));
  ASSERT_TRUE(parsed.ok());
  const auto solved = SolveTask(*parsed.task, nullptr);
  ASSERT_TRUE(solved.result);
  for (const char* key : {"savings_vs_rigid", "stiffness"}) {
    json result = *solved.result;
    result[std::string(key) + "_renamed"] = result[key];
    result.erase(key);
    try {
      ListFieldsOf(result);
      ADD_FAILURE() << "listed a result without " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("/") + key), std::string::npos) << e.what();
    }
  }
}

TEST(ListFieldsTest, TheWorkersFormRoundTripsAndRefusesOthers) {
  const ResultListFields f{0.25, "[0.5,null]"};
  const ResultListFields back = ResultListFieldsFromJson(ToJson(f));
  EXPECT_EQ(back.savings_vs_rigid, f.savings_vs_rigid);
  EXPECT_EQ(back.stiffness, f.stiffness);
  const ResultListFields empty = ResultListFieldsFromJson(ToJson(ResultListFields{}));
  EXPECT_FALSE(empty.savings_vs_rigid);
  EXPECT_TRUE(empty.stiffness.empty());
  EXPECT_THROW(ResultListFieldsFromJson(json::array()), std::invalid_argument);
  EXPECT_THROW(ResultListFieldsFromJson(json::parse(R"({"stiffness": []})")),
               std::invalid_argument);
  EXPECT_THROW(
      ResultListFieldsFromJson(json::parse(R"({"savings_vs_rigid": "x", "stiffness": []})")),
      std::invalid_argument);
  EXPECT_THROW(ResultListFieldsFromJson(json::parse(R"({"savings_vs_rigid": 1})")),
               std::invalid_argument);
}

}  // namespace
}  // namespace springtune::proto
