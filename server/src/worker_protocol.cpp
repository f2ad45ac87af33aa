// The worker's progress and succeeded lines (worker_protocol.hpp).
#include "worker_protocol.hpp"

#include <stdexcept>
#include <string_view>

namespace springtune::server {
namespace {

using nlohmann::json;

std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string Prefix(const char* event, const std::string& job, const char* member) {
  return std::string(R"({"event":")") + event + R"(","job":)" + Dump(job) + ",\"" + member + "\":";
}

// The text between `prefix` and the line's last brace, when the line starts so and ends so.
std::optional<std::string_view> Between(std::string_view line, const std::string& prefix) {
  if (line.size() <= prefix.size() + 1 || line.compare(0, prefix.size(), prefix) != 0 ||
      line.back() != '}') {
    return std::nullopt;
  }
  return line.substr(prefix.size(), line.size() - prefix.size() - 1);
}

}  // namespace

std::string ProgressLine(const std::string& job, const json& progress) {
  return Prefix("progress", job, "progress") + Dump(progress) + "}";
}

std::string SucceededLine(const std::string& job, const json& result) {
  return Prefix("succeeded", job, "list") + Dump(proto::ToJson(proto::ListFieldsOf(result))) +
         ",\"result\":" + Dump(result) + "}";
}

JobLineReader::JobLineReader(const std::string& job)
    : progress_prefix_(Prefix("progress", job, "progress")),
      succeeded_prefix_(Prefix("succeeded", job, "list")) {}

std::optional<std::string> JobLineReader::Progress(const std::string& line) const {
  const auto progress = Between(line, progress_prefix_);
  if (!progress) return std::nullopt;
  return std::string(*progress);
}

std::optional<SucceededText> JobLineReader::Succeeded(const std::string& line) const {
  const auto members = Between(line, succeeded_prefix_);  // LIST,"result":RESULT
  if (!members) return std::nullopt;
  constexpr std::string_view separator = ",\"result\":";
  const std::size_t end = members->find(separator);
  if (end == std::string::npos) return std::nullopt;
  SucceededText out;
  try {
    out.list =
        proto::ResultListFieldsFromJson(json::parse(members->substr(0, end), nullptr, false));
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
  out.result = std::string(members->substr(end + separator.size()));
  return out;
}

}  // namespace springtune::server
