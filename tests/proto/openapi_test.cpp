// The OpenAPI document (openapi.hpp): the embedded text is proto/openapi.json and is OpenAPI
// 3.0.3; it has every call of server/API.md (and no other) with its status codes, headers and
// security; every $ref resolves. Its schemas are checked against the real thing with a small
// structural validator written here: every example task and test fixture validates against
// Task and a set of invalid tasks does not (each also refused by the parser, so the schema is
// neither looser nor stricter than ParseTask), and the result documents the real solver makes
// from the examples validate against Result with every member declared.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "springtune/proto/error.hpp"
#include "springtune/proto/openapi.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/proto/task_file.hpp"
#include "task_fixtures.hpp"

namespace springtune::proto {
namespace {

using nlohmann::json;
using testing::CartesianTask;
using testing::ContractTask;
using testing::OneLinkTask;
using testing::OptimizeTask;
using testing::PeaTask;
using testing::SamplesTask;
using testing::ThreeLinkTask;

std::string SourcePath(const std::string& relative) {
  return std::string(SPRINGTUNE_SOURCE_DIR) + "/" + relative;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

const json& Document() {
  static const json document = json::parse(OpenApiDocument());
  return document;
}

std::vector<std::filesystem::path> ExampleFiles() {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(SourcePath("examples"))) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// ---- a structural validator for the OpenAPI 3.0 schema subset the document uses --------------

std::size_t CodePoints(const std::string& text) {
  return static_cast<std::size_t>(std::count_if(text.begin(), text.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

bool IsInteger(const json& value) {
  if (value.is_number_integer()) return true;
  if (!value.is_number_float()) return false;
  const double x = value.get<double>();
  return std::isfinite(x) && x == std::floor(x);
}

bool HasType(const json& value, const std::string& type) {
  if (type == "object") return value.is_object();
  if (type == "array") return value.is_array();
  if (type == "string") return value.is_string();
  if (type == "boolean") return value.is_boolean();
  if (type == "number") return value.is_number();
  if (type == "integer") return IsInteger(value);
  return false;
}

// Keywords the checker enforces, and those that only annotate. Any other keyword in a schema is
// an error: the checker must never silently ignore a constraint the document states.
const std::set<std::string>& ValidationKeywords() {
  static const std::set<std::string> keywords = {"$ref",
                                                 "type",
                                                 "nullable",
                                                 "enum",
                                                 "required",
                                                 "properties",
                                                 "additionalProperties",
                                                 "items",
                                                 "minItems",
                                                 "maxItems",
                                                 "minimum",
                                                 "maximum",
                                                 "exclusiveMinimum",
                                                 "exclusiveMaximum",
                                                 "minLength",
                                                 "maxLength",
                                                 "oneOf",
                                                 "anyOf",
                                                 "allOf",
                                                 "not",
                                                 "minProperties",
                                                 "maxProperties"};
  return keywords;
}

const std::set<std::string>& AnnotationKeywords() {
  static const std::set<std::string> keywords = {"description", "default",   "example",
                                                 "title",       "format",    "discriminator",
                                                 "readOnly",    "writeOnly", "deprecated"};
  return keywords;
}

class SchemaChecker {
 public:
  // strict: an object schema with `properties` but no `additionalProperties` (an open document
  // such as Result) still refuses members it does not declare, so that a test can see that the
  // schema names every member the program writes.
  SchemaChecker(const json& document, bool strict) : document_(document), strict_(strict) {}

  // "" when the value matches, else "<JSON pointer of the value>: <why>" of the first problem.
  std::string Check(const json& schema, const json& value, const std::string& path = "",
                    int depth = 0) const {
    const std::string where = path.empty() ? "(document)" : path;
    if (depth > 64) return where + ": $ref chain too deep";
    if (!schema.is_object()) return where + ": the schema is not an object";
    for (const auto& member : schema.items()) {
      if (!ValidationKeywords().count(member.key()) && !AnnotationKeywords().count(member.key())) {
        return where + ": the checker does not support the keyword \"" + member.key() + "\"";
      }
    }
    if (const auto ref = schema.find("$ref"); ref != schema.end()) {
      const json* target = Resolve(*ref);
      if (target == nullptr) return where + ": unresolved $ref " + ref->dump();
      return Check(*target, value, path, depth + 1);  // OpenAPI 3.0: siblings are ignored
    }
    if (value.is_null()) {
      if (schema.value("nullable", false)) return "";
      if (schema.contains("type")) return where + ": null where " + Type(schema) + " is expected";
    }
    if (schema.contains("type") && !HasType(value, schema["type"].get<std::string>())) {
      return where + ": expected " + Type(schema) + ", got " + value.dump().substr(0, 80);
    }
    if (const auto e = schema.find("enum"); e != schema.end()) {
      if (std::find(e->begin(), e->end(), value) == e->end()) {
        return where + ": " + value.dump() + " is not one of " + e->dump();
      }
    }
    std::string problem = CheckNumber(schema, value, where);
    if (problem.empty()) problem = CheckString(schema, value, where);
    if (problem.empty()) problem = CheckArray(schema, value, path, depth);
    if (problem.empty()) problem = CheckObject(schema, value, path, depth);
    if (problem.empty()) problem = CheckCombinations(schema, value, path, depth);
    return problem;
  }

  std::string CheckComponent(const std::string& name, const json& value) const {
    return Check({{"$ref", "#/components/schemas/" + name}}, value);
  }

  const json* Resolve(const json& ref) const {
    if (!ref.is_string()) return nullptr;
    const std::string& text = ref.get_ref<const std::string&>();
    if (text.rfind("#/", 0) != 0) return nullptr;
    try {
      const json::json_pointer pointer(text.substr(1));
      return document_.contains(pointer) ? &document_.at(pointer) : nullptr;
    } catch (const json::exception&) {
      return nullptr;
    }
  }

 private:
  static std::string Type(const json& schema) { return schema.value("type", std::string("?")); }

  static std::string CheckNumber(const json& schema, const json& value, const std::string& where) {
    if (!value.is_number()) return "";
    const double x = value.get<double>();
    if (schema.contains("minimum")) {
      const double lo = schema["minimum"].get<double>();
      const bool exclusive = schema.value("exclusiveMinimum", false);
      if (exclusive ? !(x > lo) : !(x >= lo)) {
        return where + ": " + value.dump() + (exclusive ? " <= " : " < ") +
               schema["minimum"].dump();
      }
    }
    if (schema.contains("maximum")) {
      const double hi = schema["maximum"].get<double>();
      const bool exclusive = schema.value("exclusiveMaximum", false);
      if (exclusive ? !(x < hi) : !(x <= hi)) {
        return where + ": " + value.dump() + (exclusive ? " >= " : " > ") +
               schema["maximum"].dump();
      }
    }
    return "";
  }

  static std::string CheckString(const json& schema, const json& value, const std::string& where) {
    if (!value.is_string()) return "";
    const std::size_t n = CodePoints(value.get_ref<const std::string&>());
    if (schema.contains("minLength") && n < schema["minLength"].get<std::size_t>()) {
      return where + ": shorter than " + schema["minLength"].dump() + " characters";
    }
    if (schema.contains("maxLength") && n > schema["maxLength"].get<std::size_t>()) {
      return where + ": longer than " + schema["maxLength"].dump() + " characters";
    }
    return "";
  }

  std::string CheckArray(const json& schema, const json& value, const std::string& path,
                         int depth) const {
    if (!value.is_array()) return "";
    const std::string where = path.empty() ? "(document)" : path;
    if (schema.contains("minItems") && value.size() < schema["minItems"].get<std::size_t>()) {
      return where + ": fewer than " + schema["minItems"].dump() + " items";
    }
    if (schema.contains("maxItems") && value.size() > schema["maxItems"].get<std::size_t>()) {
      return where + ": more than " + schema["maxItems"].dump() + " items";
    }
    if (const auto items = schema.find("items"); items != schema.end()) {
      for (std::size_t i = 0; i < value.size(); ++i) {
        std::string problem = Check(*items, value[i], path + "/" + std::to_string(i), depth + 1);
        if (!problem.empty()) return problem;
      }
    }
    return "";
  }

  std::string CheckObject(const json& schema, const json& value, const std::string& path,
                          int depth) const {
    if (!value.is_object()) return "";
    const std::string where = path.empty() ? "(document)" : path;
    if (const auto required = schema.find("required"); required != schema.end()) {
      for (const json& name : *required) {
        if (!value.contains(name.get<std::string>())) {
          return where + ": missing required member " + name.dump();
        }
      }
    }
    if (schema.contains("minProperties") &&
        value.size() < schema["minProperties"].get<std::size_t>()) {
      return where + ": fewer than " + schema["minProperties"].dump() + " members";
    }
    if (schema.contains("maxProperties") &&
        value.size() > schema["maxProperties"].get<std::size_t>()) {
      return where + ": more than " + schema["maxProperties"].dump() + " members";
    }
    const json empty = json::object();
    const auto properties_it = schema.find("properties");
    const json& properties = properties_it == schema.end() ? empty : *properties_it;
    const auto additional = schema.find("additionalProperties");
    for (const auto& member : value.items()) {
      const std::string child = path + "/" + EscapePointerToken(member.key());
      if (const auto p = properties.find(member.key()); p != properties.end()) {
        std::string problem = Check(*p, member.value(), child, depth + 1);
        if (!problem.empty()) return problem;
      } else if (additional != schema.end() && additional->is_boolean()) {
        if (!additional->get<bool>()) return child + ": unknown member (additionalProperties)";
      } else if (additional != schema.end()) {
        std::string problem = Check(*additional, member.value(), child, depth + 1);
        if (!problem.empty()) return problem;
      } else if (strict_ && properties_it != schema.end()) {
        return child + ": a member the schema does not declare";
      }
    }
    return "";
  }

  std::string CheckCombinations(const json& schema, const json& value, const std::string& path,
                                int depth) const {
    const std::string where = path.empty() ? "(document)" : path;
    if (const auto one_of = schema.find("oneOf"); one_of != schema.end()) {
      int matches = 0;
      std::string why;
      for (const json& branch : *one_of) {
        const std::string problem = Check(branch, value, path, depth + 1);
        if (problem.empty()) {
          ++matches;
        } else {
          why += (why.empty() ? "" : "; ") + problem;
        }
      }
      if (matches != 1) {
        return where + ": matches " + std::to_string(matches) + " of the oneOf branches (" + why +
               ")";
      }
    }
    if (const auto any_of = schema.find("anyOf"); any_of != schema.end()) {
      const bool any = std::any_of(any_of->begin(), any_of->end(), [&](const json& branch) {
        return Check(branch, value, path, depth + 1).empty();
      });
      if (!any) return where + ": matches none of the anyOf branches";
    }
    if (const auto all_of = schema.find("allOf"); all_of != schema.end()) {
      for (const json& branch : *all_of) {
        std::string problem = Check(branch, value, path, depth + 1);
        if (!problem.empty()) return problem;
      }
    }
    if (const auto n = schema.find("not"); n != schema.end()) {
      if (Check(*n, value, path, depth + 1).empty()) return where + ": matches a `not` schema";
    }
    return "";
  }

  const json& document_;
  bool strict_;
};

// Calls f(schema, where) on every schema of the document: components/schemas, and those of
// parameters, headers and media types, with their subschemas.
void ForEachSchema(const json& schema, const std::string& where,
                   const std::function<void(const json&, const std::string&)>& f) {
  if (!schema.is_object()) return;
  f(schema, where);
  if (const auto p = schema.find("properties"); p != schema.end()) {
    for (const auto& member : p->items()) {
      ForEachSchema(member.value(), where + "/properties/" + member.key(), f);
    }
  }
  for (const char* key : {"items", "additionalProperties", "not"}) {
    if (const auto s = schema.find(key); s != schema.end()) ForEachSchema(*s, where + "/" + key, f);
  }
  for (const char* key : {"oneOf", "anyOf", "allOf"}) {
    if (const auto list = schema.find(key); list != schema.end()) {
      for (std::size_t i = 0; i < list->size(); ++i) {
        ForEachSchema((*list)[i], where + "/" + key + "/" + std::to_string(i), f);
      }
    }
  }
}

void ForEachDocumentSchema(const std::function<void(const json&, const std::string&)>& f) {
  // Every "schema" member anywhere (parameters, headers, media types) and every component.
  std::function<void(const json&, const std::string&)> walk = [&](const json& node,
                                                                  const std::string& where) {
    if (node.is_object()) {
      for (const auto& member : node.items()) {
        const std::string child = where + "/" + EscapePointerToken(member.key());
        if (member.key() == "schema") {
          ForEachSchema(member.value(), child, f);
        } else if (member.key() == "schemas" && where == "/components") {
          for (const auto& s : member.value().items()) {
            ForEachSchema(s.value(), child + "/" + s.key(), f);
          }
        } else {
          walk(member.value(), child);
        }
      }
    } else if (node.is_array()) {
      for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], where + "/" + std::to_string(i));
    }
  };
  walk(Document(), "");
}

// ---- the document itself ----------------------------------------------------------------------

TEST(OpenApiDocumentTest, EmbeddedTextIsTheFileOnDisk) {
  const std::string& text = OpenApiDocument();
  const std::string file = ReadFile(SourcePath("proto/openapi.json"));
  const auto differ = std::mismatch(text.begin(), text.end(), file.begin(), file.end());
  // Not EXPECT_EQ: it would print both documents. Rebuild after editing proto/openapi.json.
  EXPECT_TRUE(text == file) << "the embedded text (" << text.size() << " bytes) and the file ("
                            << file.size() << " bytes) differ from byte "
                            << (differ.first - text.begin());
  EXPECT_TRUE(json::accept(text));
  EXPECT_EQ(&text, &OpenApiDocument());  // one string, built once
}

TEST(OpenApiDocumentTest, IsOpenApi303WithInfoAndBearerAuth) {
  const json& doc = Document();
  EXPECT_EQ(doc.at("openapi"), "3.0.3");
  EXPECT_EQ(doc.at("info").at("version"), "1");
  EXPECT_FALSE(doc.at("info").at("title").get<std::string>().empty());
  EXPECT_NE(doc.at("info").at("description").get<std::string>().find("proto/README.md"),
            std::string::npos);
  const json& bearer = doc.at("components").at("securitySchemes").at("bearerAuth");
  EXPECT_EQ(bearer.at("type"), "http");
  EXPECT_EQ(bearer.at("scheme"), "bearer");
  EXPECT_EQ(doc.at("security"), json::parse(R"([{"bearerAuth": []}])"));
  for (const char* name :
       {"Task", "Result", "Error", "ErrorDocument", "Job", "JobList", "Progress"}) {
    EXPECT_TRUE(doc.at("components").at("schemas").contains(name)) << name;
  }
}

// The calls of server/API.md's table: ("POST", "/v1/jobs"), ... read from the file itself.
std::set<std::pair<std::string, std::string>> ApiMdCalls() {
  std::istringstream in(ReadFile(SourcePath("server/API.md")));
  std::set<std::pair<std::string, std::string>> calls;
  std::string line;
  bool in_calls = false;
  while (std::getline(in, line)) {
    if (line.rfind("## ", 0) == 0) in_calls = line == "## Calls";
    if (!in_calls || line.rfind("| `", 0) != 0) continue;
    const std::size_t end = line.find('`', 3);
    std::istringstream call(line.substr(3, end - 3));
    std::string method, target;
    call >> method >> target;
    std::transform(method.begin(), method.end(), method.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    calls.emplace(method, target.substr(0, target.find('?')));
  }
  return calls;
}

TEST(OpenApiDocumentTest, HasEveryCallOfApiMdAndNoOther) {
  const auto calls = ApiMdCalls();
  EXPECT_GE(calls.size(), 8u);
  const json& paths = Document().at("paths");
  for (const auto& [method, path] : calls) {
    EXPECT_TRUE(paths.contains(path) && paths[path].contains(method))
        << method << " " << path << " of server/API.md is not in the document";
  }
  const std::set<std::string> methods = {"get",   "put",     "post", "delete",
                                         "patch", "options", "head", "trace"};
  for (const auto& [path, item] : paths.items()) {
    for (const auto& [method, operation] : item.items()) {
      if (!methods.count(method)) continue;
      EXPECT_TRUE(calls.count({method, path})) << method << " " << path << " is not in API.md";
      EXPECT_TRUE(operation.contains("operationId")) << method << " " << path;
    }
  }
}

// A response, its $ref (components/responses) resolved.
const json& ResponseOf(const std::string& path, const std::string& method,
                       const std::string& status) {
  const json& response = Document().at("paths").at(path).at(method).at("responses").at(status);
  if (!response.contains("$ref")) return response;
  const json* target = SchemaChecker(Document(), false).Resolve(response["$ref"]);
  EXPECT_NE(target, nullptr) << response.dump();
  return target != nullptr ? *target : response;
}

TEST(OpenApiDocumentTest, EveryStatusCodeOfApiMd) {
  const std::map<std::pair<std::string, std::string>, std::set<std::string>> expected = {
      {{"post", "/v1/jobs"}, {"202", "400", "401", "403", "413", "422", "429", "503"}},
      {{"get", "/v1/jobs"}, {"200", "400", "401", "403"}},
      {{"get", "/v1/jobs/{id}"}, {"200", "304", "401", "403", "404"}},  // 304: issue 17
      {{"delete", "/v1/jobs/{id}"}, {"200", "401", "403", "404", "409"}},
      {{"get", "/v1/jobs/{id}/events"}, {"200", "401", "403", "404"}},
      {{"get", "/healthz"}, {"200", "503"}},
      {{"get", "/metrics"}, {"200", "401", "403"}},
      {{"get", "/v1/openapi.json"}, {"200"}},
  };
  for (const auto& [call, statuses] : expected) {
    const json& responses = Document().at("paths").at(call.second).at(call.first).at("responses");
    std::set<std::string> got;
    for (const auto& r : responses.items()) got.insert(r.key());
    EXPECT_EQ(got, statuses) << call.first << " " << call.second;
    for (const std::string& status : statuses) {
      const json& response = ResponseOf(call.second, call.first, status);
      EXPECT_TRUE(response.contains("description")) << call.second << " " << status;
      // Every 4xx/5xx is the error document, but for /healthz's {"status": "draining"}.
      if (status[0] < '4' || call.second == "/healthz") continue;
      EXPECT_EQ(response.at("content").at("application/json").at("schema"),
                json::parse(R"({"$ref": "#/components/schemas/ErrorDocument"})"))
          << call.first << " " << call.second << " " << status;
    }
  }
}

TEST(OpenApiDocumentTest, SecurityHeadersParametersAndMediaTypes) {
  const json& paths = Document().at("paths");
  // No token on these (the dashboard's files hold no data); every other call inherits
  // bearerAuth and answers 401 and 403.
  const std::set<std::string> open = {"/healthz", "/v1/openapi.json", "/", "/assets/{file}"};
  for (const std::string& path : open) {
    EXPECT_EQ(paths.at(path).at("get").at("security"), json::array()) << path;
  }
  for (const auto& [path, item] : paths.items()) {
    for (const auto& [method, operation] : item.items()) {
      if (method == "parameters" || open.count(path)) continue;
      EXPECT_FALSE(operation.contains("security")) << method << " " << path;
      EXPECT_TRUE(operation.at("responses").contains("401")) << method << " " << path;
    }
  }
  EXPECT_TRUE(ResponseOf("/v1/jobs", "post", "202").at("headers").contains("Location"));
  EXPECT_TRUE(ResponseOf("/v1/jobs", "post", "429").at("headers").contains("Retry-After"));
  EXPECT_TRUE(ResponseOf("/v1/jobs", "post", "401").at("headers").contains("WWW-Authenticate"));
  EXPECT_EQ(paths.at("/v1/jobs")
                .at("post")
                .at("requestBody")
                .at("content")
                .at("application/json")
                .at("schema"),
            json::parse(R"({"$ref": "#/components/schemas/Task"})"));

  const SchemaChecker resolver(Document(), false);
  std::map<std::string, json> parameters;  // "in:name" -> parameter
  for (const char* path : {"/v1/jobs", "/v1/jobs/{id}"}) {
    for (const auto& [key, node] : paths.at(path).items()) {
      std::vector<json> list;
      if (key == "parameters") list = node.get<std::vector<json>>();
      if (node.is_object() && node.contains("parameters")) {
        list = node["parameters"].get<std::vector<json>>();
      }
      for (const json& p : list) {
        const json* resolved = p.contains("$ref") ? resolver.Resolve(p["$ref"]) : &p;
        ASSERT_NE(resolved, nullptr) << p.dump();
        parameters[(*resolved)["in"].get<std::string>() + ":" +
                   (*resolved)["name"].get<std::string>()] = *resolved;
      }
    }
  }
  ASSERT_TRUE(parameters.count("header:Idempotency-Key"));
  ASSERT_TRUE(parameters.count("query:limit"));
  ASSERT_TRUE(parameters.count("query:before"));
  ASSERT_TRUE(parameters.count("path:id"));
  const json& limit = parameters["query:limit"].at("schema");
  EXPECT_EQ(limit.at("minimum"), 1);
  EXPECT_EQ(limit.at("maximum"), 1000);
  EXPECT_EQ(limit.at("default"), 50);

  EXPECT_TRUE(
      ResponseOf("/v1/jobs/{id}/events", "get", "200").at("content").contains("text/event-stream"));
  EXPECT_TRUE(ResponseOf("/metrics", "get", "200").at("content").contains("text/plain"));
}

TEST(OpenApiDocumentTest, EveryRefResolvesToAComponent) {
  const SchemaChecker resolver(Document(), false);
  int refs = 0;
  std::function<void(const json&, const std::string&)> walk = [&](const json& node,
                                                                  const std::string& where) {
    if (node.is_object()) {
      if (const auto ref = node.find("$ref"); ref != node.end()) {
        ++refs;
        EXPECT_TRUE(ref->is_string() && ref->get<std::string>().rfind("#/components/", 0) == 0)
            << where << ": " << ref->dump();
        EXPECT_NE(resolver.Resolve(*ref), nullptr) << where << ": " << ref->dump();
      }
      for (const auto& member : node.items()) {
        walk(member.value(), where + "/" + EscapePointerToken(member.key()));
      }
    } else if (node.is_array()) {
      for (std::size_t i = 0; i < node.size(); ++i) walk(node[i], where + "/" + std::to_string(i));
    }
  };
  walk(Document(), "");
  EXPECT_GE(refs, 50);
  // The discriminator's mapping names components too.
  for (const auto& [value, ref] : Document()
                                      .at("components")
                                      .at("schemas")
                                      .at("Actuator")
                                      .at("discriminator")
                                      .at("mapping")
                                      .items()) {
    EXPECT_NE(resolver.Resolve(ref), nullptr) << value;
  }
}

// Every schema uses only keywords the checker enforces (or annotations), names only declared
// members in `required`, and has a `default` that satisfies it.
TEST(OpenApiDocumentTest, SchemasAreWellFormedForTheChecker) {
  const SchemaChecker checker(Document(), false);
  int schemas = 0;
  ForEachDocumentSchema([&](const json& schema, const std::string& where) {
    ++schemas;
    for (const auto& member : schema.items()) {
      EXPECT_TRUE(ValidationKeywords().count(member.key()) ||
                  AnnotationKeywords().count(member.key()))
          << where << ": keyword " << member.key();
    }
    if (schema.contains("required") && schema.contains("properties")) {
      for (const json& name : schema["required"]) {
        EXPECT_TRUE(schema["properties"].contains(name.get<std::string>()))
            << where << ": required " << name;
      }
    }
    if (schema.contains("default")) {
      json without = schema;
      without.erase("default");
      EXPECT_EQ(checker.Check(without, schema["default"]), "") << where << ": default";
    }
  });
  EXPECT_GE(schemas, 100);
}

// ---- Task ---------------------------------------------------------------------------------------

TEST(OpenApiTaskSchemaTest, EveryExampleValidates) {
  const SchemaChecker checker(Document(), false);
  const auto files = ExampleFiles();
  EXPECT_GE(files.size(), 5u);
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    std::string text = ReadFile(file.string());
    ASSERT_FALSE(InlineUrdfFile(&text, file.parent_path().string()).has_value());
    const ParsedTask parsed = ParseTask(text);
    EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->message : "");
    EXPECT_EQ(checker.CheckComponent("Task", json::parse(text)), "");
  }
}

// Valid tasks the parser accepts, close to the limits: the schema must accept them too.
std::vector<std::pair<std::string, json>> ValidTasks() {
  std::vector<std::pair<std::string, json>> tasks = {
      {"contract", ContractTask()}, {"samples", SamplesTask()},     {"pea", PeaTask()},
      {"optimize", OptimizeTask()}, {"cartesian", CartesianTask()}, {"three_link", ThreeLinkTask()},
      {"one_link", OneLinkTask()},
  };
  auto add = [&](const std::string& name, json task, const std::function<void(json&)>& edit) {
    edit(task);
    tasks.emplace_back(name, std::move(task));
  };
  add("unbounded stiffness (null)", ContractTask(),
      [](json& t) { t["actuator"]["joints"][0]["stiffness"]["max"] = nullptr; });
  add("stiffness max left out", ContractTask(),
      [](json& t) { t["actuator"]["joints"][1]["stiffness"].erase("max"); });
  add("integral float", ContractTask(), [](json& t) { t["output"]["samples"] = 256.0; });
  add("output limits", ContractTask(), [](json& t) {
    t["output"] = {{"samples", 2}, {"sweep_points", 0}};
  });
  add("integration automatic", ContractTask(), [](json& t) {
    t["integration"] = {{"samples", 0}, {"tolerance", 1e-3}};
  });
  add("integration fixed", ContractTask(), [](json& t) {
    t["integration"] = {{"samples", 16}, {"tolerance", 1e-14}};
  });
  add("no motor for J2", ContractTask(), [](json& t) {
    for (json& joint : t["actuator"]["joints"]) joint.erase("motor");
  });
  add("pea with zero stiffness and a catalogue", PeaTask(), [](json& t) {
    t["actuator"]["joints"][0]["stiffness"] = {{"min", 0.0}, {"catalogue", {0.0, 0.5}}};
  });
  add("recovery 1", ContractTask(),
      [](json& t) { t["actuator"]["joints"][0]["motor"]["recovery"] = 1.0; });
  add("cos only", ContractTask(),
      [](json& t) { t["trajectory"]["fourier"]["joints"][0].erase("sin"); });
  add("constant joint", ContractTask(), [](json& t) {
    t["trajectory"]["fourier"]["joints"][1] = {{"offset", 0.2}, {"cos", json::array()}};
  });
  add("samples with max_harmonic", SamplesTask(9),
      [](json& t) { t["trajectory"]["samples"]["max_harmonic"] = 4; });
  add("name of 200 two-byte characters", ContractTask(), [](json& t) {
    std::string name;
    for (int i = 0; i < kMaxNameLength; ++i) name += "\xC3\xA9";
    t["name"] = name;
  });
  add("every optimize member", OptimizeTask(), [](json& t) {
    json& o = t["trajectory"]["optimize"];
    o["waypoints"][1]["rest"] = false;
    o["joint_limits"] = {{{"min", -3.0}, {"max", 3.0}}, {{"min", -3.0}, {"max", 3.0}}};
    o["torque_limit"] = {nullptr, 2.5};
    o["speed_limit"] = {10.0, nullptr};
    o["harmonics"] = 2;
    o["max_harmonics"] = 50;
    o["samples"] = 65536;
    o["solver"] = {{"max_iterations", 100000}, {"tolerance", 1e-2}, {"time_limit", 86400}};
  });
  add("optimize samples automatic", OptimizeTask(),
      [](json& t) { t["trajectory"]["optimize"]["samples"] = 0; });
  add("elbow down", CartesianTask(), [](json& t) {
    for (json& w : t["trajectory"]["optimize"]["waypoints"]) w["elbow"] = "down";
  });
  return tasks;
}

TEST(OpenApiTaskSchemaTest, AcceptsWhatTheParserAccepts) {
  const SchemaChecker checker(Document(), false);
  for (const auto& [name, task] : ValidTasks()) {
    SCOPED_TRACE(name);
    const ParsedTask parsed = ParseTaskJson(task);
    ASSERT_TRUE(parsed.ok()) << "the case itself is invalid: " << parsed.error->message;
    EXPECT_EQ(checker.CheckComponent("Task", task), "");
  }
}

struct InvalidTask {
  std::string name;
  std::string code;  // what ParseTaskJson answers
  std::function<json()> make;
};

json Edited(json task, const std::function<void(json&)>& edit) {
  edit(task);
  return task;
}

std::vector<InvalidTask> InvalidTasks() {
  auto contract = [](const std::function<void(json&)>& edit) {
    return [edit] { return Edited(ContractTask(), edit); };
  };
  auto optimize = [](const std::function<void(json&)>& edit) {
    return [edit] { return Edited(OptimizeTask(), edit); };
  };
  auto cartesian = [](const std::function<void(json&)>& edit) {
    return [edit] { return Edited(CartesianTask(), edit); };
  };
  return {
      {"unknown top-level member", "unknown_field", contract([](json& t) { t["nmae"] = "x"; })},
      {"unknown link member", "unknown_field",
       contract([](json& t) { t["robot"]["links"][0]["lenght"] = 0.1; })},
      {"unknown stiffness member", "unknown_field",
       contract([](json& t) { t["actuator"]["joints"][0]["stiffness"]["maximum"] = 1.0; })},
      {"unknown output member", "unknown_field",
       contract([](json& t) { t["output"]["sample"] = 256; })},
      {"unknown solver member", "unknown_field", optimize([](json& t) {
         t["trajectory"]["optimize"]["solver"] = {{"iterations", 5}};
       })},
      {"unknown trajectory kind", "unknown_field", contract([](json& t) {
         t["trajectory"] = {{"spline", json::object()}};
       })},
      {"index J3", "invalid_value", contract([](json& t) { t["index"] = "J3"; })},
      {"plane diagonal", "invalid_value",
       contract([](json& t) { t["robot"]["plane"] = "diagonal"; })},
      {"actuator type spring", "invalid_value",
       contract([](json& t) { t["actuator"]["type"] = "spring"; })},
      {"elbow sideways", "invalid_value",
       cartesian([](json& t) { t["trajectory"]["optimize"]["waypoints"][0]["elbow"] = "side"; })},
      {"index not a string", "type_error", contract([](json& t) { t["index"] = 2; })},
      {"robot missing", "missing_field", contract([](json& t) { t.erase("robot"); })},
      {"trajectory missing", "missing_field", contract([](json& t) { t.erase("trajectory"); })},
      {"link mass missing", "missing_field",
       contract([](json& t) { t["robot"]["links"][1].erase("mass"); })},
      {"motor recovery missing", "missing_field",
       contract([](json& t) { t["actuator"]["joints"][0]["motor"].erase("recovery"); })},
      {"fourier offset missing", "missing_field",
       contract([](json& t) { t["trajectory"]["fourier"]["joints"][0].erase("offset"); })},
      {"pea joint without preload", "missing_field",
       [] {
         return Edited(PeaTask(), [](json& t) { t["actuator"]["joints"][0].erase("preload"); });
       }},
      {"sea joint with preload", "invalid_value", contract([](json& t) {
         t["actuator"]["joints"][0]["preload"] = {{"min", 0.0}, {"max", 1.0}};
       })},
      {"no trajectory kind", "missing_field",
       contract([](json& t) { t["trajectory"] = json::object(); })},
      {"two trajectory kinds", "invalid_value",
       [] {
         json t = ContractTask();
         t["trajectory"]["samples"] = SamplesTask()["trajectory"]["samples"];
         return t;
       }},
      {"waypoint with q and point", "invalid_value", optimize([](json& t) {
         t["trajectory"]["optimize"]["waypoints"][0]["point"] = {0.1, 0.1};
       })},
      {"waypoint with neither q nor point", "missing_field",
       optimize([](json& t) { t["trajectory"]["optimize"]["waypoints"][0].erase("q"); })},
      {"waypoint with q and elbow", "invalid_value",
       optimize([](json& t) { t["trajectory"]["optimize"]["waypoints"][0]["elbow"] = "up"; })},
      // Three numbers are a URDF robot's [x, y, z]: the schema cannot tie the count to the
      // robot's kind, so its case is four (the parser refuses three on a planar arm too).
      {"point of four numbers", "invalid_value", cartesian([](json& t) {
         t["trajectory"]["optimize"]["waypoints"][0]["point"] = {0.1, 0.1, 0.0, 0.0};
       })},
      {"negative waypoint time", "invalid_value",
       optimize([](json& t) { t["trajectory"]["optimize"]["waypoints"][0]["time"] = -1.0; })},
      {"no waypoints", "invalid_value",
       optimize([](json& t) { t["trajectory"]["optimize"]["waypoints"] = json::array(); })},
      {"rest not a boolean", "type_error",
       optimize([](json& t) { t["trajectory"]["optimize"]["waypoints"][0]["rest"] = 1; })},
      {"output samples 1", "invalid_value", contract([](json& t) { t["output"]["samples"] = 1; })},
      {"output samples 2.5", "type_error", contract([](json& t) { t["output"]["samples"] = 2.5; })},
      {"sweep points 10001", "invalid_value",
       contract([](json& t) { t["output"]["sweep_points"] = 10001; })},
      {"recovery 1.5", "invalid_value",
       contract([](json& t) { t["actuator"]["joints"][0]["motor"]["recovery"] = 1.5; })},
      {"sea stiffness min 0", "invalid_value",
       contract([](json& t) { t["actuator"]["joints"][0]["stiffness"]["min"] = 0.0; })},
      {"link length 0", "invalid_value",
       contract([](json& t) { t["robot"]["links"][0]["length"] = 0.0; })},
      {"negative damping", "invalid_value",
       contract([](json& t) { t["robot"]["links"][0]["damping"] = -0.1; })},
      {"period 0", "invalid_value",
       contract([](json& t) { t["trajectory"]["fourier"]["period"] = 0.0; })},
      {"period as a string", "type_error",
       contract([](json& t) { t["trajectory"]["fourier"]["period"] = "1.4"; })},
      {"no links", "invalid_value", contract([](json& t) { t["robot"]["links"] = json::array(); })},
      {"empty catalogue", "invalid_value", contract([](json& t) {
         t["actuator"]["joints"][0]["stiffness"]["catalogue"] = json::array();
       })},
      {"catalogue spring of 0 on a sea", "invalid_value", contract([](json& t) {
         t["actuator"]["joints"][0]["stiffness"]["catalogue"] = {0.0, 0.1};
       })},
      {"name of 201 characters", "too_large",
       contract([](json& t) { t["name"] = std::string(201, 'x'); })},
      {"optimize samples 8", "invalid_value",
       optimize([](json& t) { t["trajectory"]["optimize"]["samples"] = 8; })},
      {"integration samples 8", "invalid_value", contract([](json& t) {
         t["integration"] = {{"samples", 8}};
       })},
      {"integration tolerance 0.1", "invalid_value", contract([](json& t) {
         t["integration"] = {{"tolerance", 0.1}};
       })},
      {"harmonics 51", "too_large",
       optimize([](json& t) { t["trajectory"]["optimize"]["harmonics"] = 51; })},
      {"max_harmonics 0", "invalid_value",
       optimize([](json& t) { t["trajectory"]["optimize"]["max_harmonics"] = 0; })},
      {"time limit 0", "invalid_value", optimize([](json& t) {
         t["trajectory"]["optimize"]["solver"] = {{"time_limit", 0.0}};
       })},
      {"solver tolerance 1", "invalid_value", optimize([](json& t) {
         t["trajectory"]["optimize"]["solver"] = {{"tolerance", 1.0}};
       })},
      {"torque limit 0", "invalid_value", optimize([](json& t) {
         t["trajectory"]["optimize"]["torque_limit"] = {0.0, nullptr};
       })},
      {"joint limit without max", "missing_field", optimize([](json& t) {
         t["trajectory"]["optimize"]["joint_limits"] = {{{"min", -1.0}}, {{"min", -1.0}}};
       })},
      {"max_harmonic 0", "out_of_range",
       [] {
         return Edited(SamplesTask(),
                       [](json& t) { t["trajectory"]["samples"]["max_harmonic"] = 0; });
       }},
      {"two samples", "invalid_value",
       [] {
         return Edited(SamplesTask(), [](json& t) {
           t["trajectory"]["samples"]["q"] = {{0.0, 1.0}, {0.0, 1.0}};
         });
       }},
      {"too many harmonics", "too_large", contract([](json& t) {
         t["trajectory"]["fourier"]["joints"][0]["cos"] = json(std::vector<double>(201, 0.0));
       })},
      {"task not an object", "type_error", [] { return json::array(); }},
  };
}

TEST(OpenApiTaskSchemaTest, RejectsWhatTheParserRejects) {
  const SchemaChecker checker(Document(), false);
  for (const InvalidTask& c : InvalidTasks()) {
    SCOPED_TRACE(c.name);
    const json task = c.make();
    const ParsedTask parsed = ParseTaskJson(task);
    ASSERT_FALSE(parsed.ok()) << "the case itself is valid";
    EXPECT_EQ(parsed.error->code, c.code) << parsed.error->message;
    EXPECT_NE(checker.CheckComponent("Task", task), "") << "the schema accepts it";
  }
}

// ---- Result, Error, jobs
// --------------------------------------------------------------------------

json SolvedResult(const std::string& example) {
  std::string text = ReadFile(SourcePath("examples/" + example));
  EXPECT_FALSE(InlineUrdfFile(&text, SourcePath("examples")).has_value());
  const ParsedTask parsed = ParseTask(text);
  EXPECT_TRUE(parsed.ok()) << (parsed.error ? parsed.error->message : "");
  if (!parsed.ok()) return nullptr;
  const SolveOutcome outcome = SolveTask(*parsed.task);
  EXPECT_TRUE(outcome.result.has_value()) << (outcome.error ? outcome.error->message : "");
  return outcome.result ? *outcome.result : json(nullptr);
}

TEST(OpenApiResultSchemaTest, Table2SeaJ2ResultValidates) {
  const json result = SolvedResult("table2_sea_j2.json");
  ASSERT_TRUE(result.is_object());
  // strict: every member the solver writes is declared in the schema.
  EXPECT_EQ(SchemaChecker(Document(), true).CheckComponent("Result", result), "");
  // And the schema is not vacuous: a mangled result is refused.
  const SchemaChecker checker(Document(), false);
  EXPECT_NE(checker.CheckComponent("Result", Edited(result, [](json& r) { r.erase("indices"); })),
            "");
  EXPECT_NE(checker.CheckComponent(
                "Result", Edited(result, [](json& r) { r["comparison"][0]["label"] = "best"; })),
            "");
  EXPECT_NE(
      checker.CheckComponent("Result", Edited(result, [](json& r) { r["stiffness"][0] = "0.2"; })),
      "");
  EXPECT_NE(checker.CheckComponent(
                "Result", Edited(result, [](json& r) { r["solver"]["status"] = "infeasible"; })),
            "");
}

// The result of every example (fourier, samples, PEA, JT, optimize with and without sinusoid).
class OpenApiExampleResultTest : public ::testing::TestWithParam<std::string> {};

TEST_P(OpenApiExampleResultTest, ValidatesWithEveryMemberDeclared) {
  const json result = SolvedResult(GetParam());
  ASSERT_TRUE(result.is_object());
  EXPECT_EQ(SchemaChecker(Document(), true).CheckComponent("Result", result), "");
}

std::vector<std::string> ExampleNames() {
  std::vector<std::string> names;
  for (const auto& file : ExampleFiles()) names.push_back(file.filename().string());
  return names;
}

INSTANTIATE_TEST_SUITE_P(Examples, OpenApiExampleResultTest, ::testing::ValuesIn(ExampleNames()),
                         [](const ::testing::TestParamInfo<std::string>& info) {
                           std::string name = info.param.substr(0, info.param.rfind('.'));
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });

TEST(OpenApiErrorSchemaTest, ParserErrorsValidate) {
  const SchemaChecker checker(Document(), true);
  for (const char* text : {"{not json", R"({"robot": 1})", "[]"}) {
    SCOPED_TRACE(text);
    const ParsedTask parsed = ParseTask(text);
    ASSERT_FALSE(parsed.ok());
    const json document = ErrorDocument(*parsed.error);
    EXPECT_EQ(checker.CheckComponent("ErrorDocument", document), "");
    EXPECT_EQ(checker.CheckComponent("Error", document["error"]), "");
  }
  EXPECT_NE(checker.CheckComponent("ErrorDocument", json::parse(R"({"code": "x"})")), "");
  EXPECT_NE(checker.CheckComponent("Error", json::parse(R"({"message": "no code"})")), "");
}

TEST(OpenApiJobSchemaTest, DocumentsOfApiMdValidate) {
  const SchemaChecker checker(Document(), true);
  const std::string id = "9f0c2d0e6b1a4c3e8d7f6a5b4c3d2e1f";
  const json queued = {{"id", id},
                       {"status", "queued"},
                       {"created_ms", 1700000000000},
                       {"attempts", 0},
                       {"progress", json::object()}};
  EXPECT_EQ(checker.CheckComponent("Job", queued), "");
  json running = queued;
  running["status"] = "running";
  running["started_ms"] = 1700000000100;
  running["attempts"] = 1;
  running["progress"] = {
      {"harmonics", 2}, {"iteration", 17}, {"objective", 0.012}, {"infeasibility", 1e-9}};
  EXPECT_EQ(checker.CheckComponent("Job", running), "");
  json failed = running;
  failed["status"] = "failed";
  failed["finished_ms"] = 1700000000200;
  failed["error"] = {{"code", "worker_crashed"}, {"message", "the worker died (signal 9)"}};
  EXPECT_EQ(checker.CheckComponent("Job", failed), "");
  EXPECT_EQ(checker.CheckComponent("JobRef", {{"id", id}, {"status", "cancelled"}}), "");
  const json listed = {{"id", id},
                       {"status", "succeeded"},
                       {"created_ms", 1700000000000},
                       {"started_ms", 1700000000100},
                       {"finished_ms", 1700000000200},
                       {"name", "Table III"},
                       {"index", "J2"},
                       {"actuator", "sea"},
                       {"trajectory", "optimize"},
                       {"savings_vs_rigid", 0.61},
                       {"stiffness", {0.157, nullptr}}};
  EXPECT_EQ(checker.CheckComponent("JobList", {{"jobs", {listed}}, {"next", id}}), "");
  json fresh = listed;
  fresh["status"] = "queued";
  fresh.erase("started_ms");
  fresh.erase("finished_ms");
  for (const char* key : {"name", "savings_vs_rigid", "stiffness"}) fresh[key] = nullptr;
  EXPECT_EQ(checker.CheckComponent("JobList", {{"jobs", {fresh}}}), "");
  fresh.erase("trajectory");
  EXPECT_NE(checker.CheckComponent("JobList", {{"jobs", {fresh}}}), "");
  EXPECT_EQ(checker.CheckComponent("StateEvent", {{"id", id}, {"status", "succeeded"}}), "");
  EXPECT_EQ(checker.CheckComponent("Health", {{"status", "ok"}, {"workers", 2}, {"queued", 0}}),
            "");
  EXPECT_EQ(checker.CheckComponent("Health", {{"status", "draining"}}), "");

  EXPECT_NE(checker.CheckComponent("Job", Edited(queued, [](json& j) { j["status"] = "done"; })),
            "");
  EXPECT_NE(checker.CheckComponent("Job", Edited(queued, [](json& j) { j.erase("id"); })), "");
  EXPECT_NE(checker.CheckComponent("Job", Edited(queued, [](json& j) { j["attempts"] = -1; })), "");
  EXPECT_NE(checker.CheckComponent("JobList", json::object()), "");
}

}  // namespace
}  // namespace springtune::proto
