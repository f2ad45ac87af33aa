// The progress display of the daemon commands (progress_display.hpp).
#include "progress_display.hpp"

#include <cstdio>
#include <utility>
#include <vector>

#include "springtune/client/client.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;

constexpr std::chrono::milliseconds kTick{125};  // eight frames a second

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

std::optional<long long> IntegerMember(const json& data, const char* name) {
  const auto it = data.find(name);
  if (it == data.end() || !it->is_number()) return std::nullopt;
  return it->is_number_float() ? static_cast<long long>(it->get<double>()) : it->get<long long>();
}

std::optional<double> NumberMember(const json& data, const char* name) {
  const auto it = data.find(name);
  if (it == data.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}

std::string StringMember(const json& data, const char* name) {
  const auto it = data.find(name);
  return it != data.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// Progress as "harmonics 3 iteration 12 objective ...", the fields there are.
std::string ProgressFields(const JobProgress& p) {
  std::string out;
  const auto add = [&](const std::string& field) {
    if (!out.empty()) out += ' ';
    out += field;
  };
  if (p.harmonics) add("harmonics " + std::to_string(*p.harmonics));
  if (p.iteration) add("iteration " + std::to_string(*p.iteration));
  if (p.objective) add("objective " + Format("%.3e", *p.objective));
  if (p.infeasibility) add("infeasibility " + Format("%.1e", *p.infeasibility));
  return out;
}

}  // namespace

void ApplyEvent(JobProgress& progress, const std::string& event, const json& data) {
  if (!data.is_object()) return;
  if (event == "state") {
    const std::string status = StringMember(data, "status");
    if (!status.empty()) progress.status = status;
  } else if (event == "progress") {
    // A field the event lacks keeps its last value: the line shows the latest of each.
    if (auto v = IntegerMember(data, "harmonics")) progress.harmonics = v;
    if (auto v = IntegerMember(data, "iteration")) progress.iteration = v;
    if (auto v = NumberMember(data, "objective")) progress.objective = v;
    if (auto v = NumberMember(data, "infeasibility")) progress.infeasibility = v;
  }
}

std::string PlainEventLine(const std::string& event, const json& data) {
  if (event == "state" && data.is_object()) {
    std::string line = "state " + StringMember(data, "status");
    const auto error = data.find("error");
    if (error != data.end() && error->is_object()) {
      line += " " + StringMember(*error, "code");
      const std::string message = StringMember(*error, "message");
      if (!message.empty()) line += ": " + message;
    }
    return line;
  }
  if (event == "progress" && data.is_object()) {
    JobProgress progress;
    ApplyEvent(progress, event, data);
    std::string fields = ProgressFields(progress);
    if (!fields.empty()) return fields;
  }
  return event + " " + data.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string TerminalLine(const JobProgress& progress, std::size_t tick, double elapsed_s,
                         std::size_t columns) {
  static constexpr char kSpinner[] = {'|', '/', '-', '\\'};
  std::string head;
  if (!IsFinalStatus(progress.status)) {
    head += kSpinner[tick % sizeof kSpinner];
    head += ' ';
  }
  head += progress.status.empty() ? "waiting" : progress.status;
  // Short labels, so that everything fits an 80-column terminal.
  std::vector<std::string> parts = {head, Format("%.1f", elapsed_s) + " s"};
  if (progress.harmonics) parts.push_back("harm " + std::to_string(*progress.harmonics));
  if (progress.iteration) parts.push_back("iter " + std::to_string(*progress.iteration));
  if (progress.objective) parts.push_back("obj " + Format("%.3e", *progress.objective));
  if (progress.infeasibility) {
    parts.push_back("infeas " + Format("%.1e", *progress.infeasibility));
  }

  const std::size_t width = columns > 1 ? columns - 1 : std::string::npos;
  std::string line = parts[0].substr(0, width);
  for (std::size_t i = 1; i < parts.size(); ++i) {
    // A field that does not fit is left out whole: a number cut short would read as another.
    if (line.size() + 2 + parts[i].size() > width) break;
    line += "  ";
    line += parts[i];
  }
  return line;
}

ProgressDisplay::ProgressDisplay(std::ostream& out, bool terminal, std::size_t columns)
    : out_(out), terminal_(terminal), columns_(columns) {
  if (terminal_) ticker_ = std::thread([this] { Tick(); });
}

ProgressDisplay::~ProgressDisplay() { Finish(); }

void ProgressDisplay::OnEvent(const std::string& event, const json& data) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  const std::string status = progress_.status;
  ApplyEvent(progress_, event, data);
  if (terminal_) {
    // A fast solver sends hundreds of events a second; the ticker shows the latest within a
    // tick, and only a change of state is drawn at once.
    if (progress_.status != status) DrawLocked();
  } else {
    out_ << PlainEventLine(event, data) << '\n' << std::flush;
  }
}

void ProgressDisplay::Note(const std::string& line) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (terminal_ && !finished_ && drawn_ > 0) {
    out_ << '\r' << std::string(drawn_, ' ') << '\r';  // blank the redrawn line, then write
    drawn_ = 0;
  }
  out_ << line << '\n';
  if (terminal_ && !finished_) DrawLocked();
  out_ << std::flush;
}

void ProgressDisplay::Finish() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (finished_) return;
    if (terminal_) {
      DrawLocked();
      out_ << '\n' << std::flush;
    }
    finished_ = true;
  }
  wake_.notify_all();
  if (ticker_.joinable()) ticker_.join();
}

void ProgressDisplay::DrawLocked() {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string line = TerminalLine(progress_, tick_, elapsed, columns_);
  out_ << '\r' << line;
  if (line.size() < drawn_) out_ << std::string(drawn_ - line.size(), ' ');
  drawn_ = line.size();  // the rest is blank now
  out_ << std::flush;
}

void ProgressDisplay::Tick() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!finished_) {
    if (wake_.wait_for(lock, kTick, [this] { return finished_; })) break;
    ++tick_;
    DrawLocked();
  }
}

}  // namespace springtune::client
