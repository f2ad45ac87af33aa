// The CLI's output formats (output_format.hpp).
#include "output_format.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <sstream>

namespace springtune::client {
namespace {

using nlohmann::json;

std::string Num(const json& v, const char* format = "%.6g") {
  if (!v.is_number()) return "-";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v.get<double>());
  return buffer;
}

std::string Full(const json& v) {
  if (!v.is_number()) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.17g", v.get<double>());
  return buffer;
}

std::string Str(const json& object, const char* key, const std::string& fallback = "") {
  if (!object.is_object()) return fallback;
  const auto it = object.find(key);
  return it != object.end() && it->is_string() ? it->get<std::string>() : fallback;
}

const json& Member(const json& object, const char* key) {
  static const json kNull;
  if (!object.is_object()) return kNull;
  const auto it = object.find(key);
  return it == object.end() ? kNull : *it;
}

// The columns a cell takes on a terminal: its code points (the units' "²" and "·" are two bytes
// of UTF-8 but one column).
std::size_t Columns(const std::string& text) {
  std::size_t n = 0;
  for (const char c : text) n += (static_cast<unsigned char>(c) & 0xC0) != 0x80 ? 1 : 0;
  return n;
}

// Rows of cells as columns padded to their widest cell, two spaces apart.
std::string Table(const std::vector<std::vector<std::string>>& rows, const std::string& indent) {
  std::vector<std::size_t> width;
  for (const auto& row : rows) {
    if (width.size() < row.size()) width.resize(row.size(), 0);
    for (std::size_t c = 0; c < row.size(); ++c) width[c] = std::max(width[c], Columns(row[c]));
  }
  std::string out;
  for (const auto& row : rows) {
    std::string line = indent;
    for (std::size_t c = 0; c < row.size(); ++c) {
      line += row[c];
      if (c + 1 < row.size()) line += std::string(width[c] - Columns(row[c]) + 2, ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

// Column names per joint: 1..n for a planar arm (joint1, joint2, ...), else the URDF names.
std::vector<std::string> JointColumns(const json& names, std::size_t n) {
  std::vector<std::string> columns;
  bool generic = true;
  for (std::size_t j = 0; j < n; ++j) {
    const std::string name = names.is_array() && j < names.size() && names[j].is_string()
                                 ? names[j].get<std::string>()
                                 : "";
    if (name != "joint" + std::to_string(j + 1)) generic = false;
    columns.push_back(name);
  }
  for (std::size_t j = 0; j < n; ++j) {
    columns[j] = generic || columns[j].empty() ? std::to_string(j + 1) : "_" + columns[j];
  }
  return columns;
}

// Joint-major sample arrays as CSV columns after `t`.
std::string SeriesCsv(const json& t, const std::vector<std::pair<std::string, const json*>>& series,
                      const std::vector<std::string>& joints) {
  std::string out = "t";
  std::vector<const json*> columns;
  for (const auto& [prefix, rows] : series) {
    if (rows == nullptr || !rows->is_array() || rows->empty()) continue;
    for (std::size_t j = 0; j < rows->size(); ++j) {
      out += "," + prefix + (j < joints.size() ? joints[j] : std::to_string(j + 1));
      columns.push_back(&(*rows)[j]);
    }
  }
  out += "\n";
  const std::size_t samples = t.is_array() ? t.size() : 0;
  for (std::size_t k = 0; k < samples; ++k) {
    out += Full(t[k]);
    for (const json* column : columns) {
      out += ",";
      if (column->is_array() && k < column->size()) out += Full((*column)[k]);
    }
    out += "\n";
  }
  return out;
}

std::string Indices(const json& indices) {
  return "J1 = " + Num(Member(indices, "J1")) + " W²·s, J2 = " + Num(Member(indices, "J2")) +
         " N²·m²·s, JT = " + Num(Member(indices, "JT")) + " J";
}

// A stiffness per joint: "0.21" or "rigid" (null for a SEA: K -> infinity).
std::string Stiffness(const json& k) { return k.is_number() ? Num(k) : "rigid"; }

bool Same(const json& a, const json& b) {
  if (a.is_null() && b.is_null()) return true;
  if (!a.is_number() || !b.is_number()) return false;
  const double x = a.get<double>(), y = b.get<double>();
  return std::fabs(x - y) <= 1e-9 * std::max(std::fabs(x), std::fabs(y));
}

}  // namespace

std::optional<OutputFormat> ParseOutputFormat(std::string_view name) {
  if (name == "json") return OutputFormat::kJson;
  if (name == "summary") return OutputFormat::kSummary;
  if (name == "csv") return OutputFormat::kCsv;
  return std::nullopt;
}

std::string ResultSummary(const json& result) {
  std::ostringstream out;
  const json& solver = Member(result, "solver");
  out << "index " << Str(result, "index", "?") << ", actuator " << Str(result, "actuator", "?")
      << ", solver " << Str(solver, "status", "?") << " ("
      << Num(Member(solver, "iterations"), "%.0f") << " iterations, ";
  if (Member(solver, "harmonics").is_number()) {
    out << Num(Member(solver, "harmonics"), "%.0f") << " harmonics, ";
  }
  out << Num(Member(solver, "time_ms"), "%.1f") << " ms)\n";
  if (!Str(result, "name").empty()) out << "name " << Str(result, "name") << "\n";

  const json& stiffness = Member(result, "stiffness");
  const json& preload = Member(result, "preload");
  const json& names = Member(result, "joint_names");
  const json* at_min = nullptr;
  const json* at_max = nullptr;
  for (const json& entry : Member(result, "comparison")) {
    if (Str(entry, "label") == "stiffness_min") at_min = &Member(entry, "stiffness");
    if (Str(entry, "label") == "stiffness_max") at_max = &Member(entry, "stiffness");
  }
  std::vector<std::vector<std::string>> springs = {{"joint", "name", "K [N·m/rad]"}};
  if (preload.is_array()) springs[0].push_back("preload [rad]");
  springs[0].push_back("");
  for (std::size_t j = 0; stiffness.is_array() && j < stiffness.size(); ++j) {
    std::vector<std::string> row = {
        std::to_string(j + 1),
        names.is_array() && j < names.size() ? names[j].get<std::string>() : "",
        Stiffness(stiffness[j])};
    if (preload.is_array()) row.push_back(j < preload.size() ? Num(preload[j]) : "-");
    std::string flag;
    if (at_min != nullptr && at_min->is_array() && j < at_min->size() &&
        Same(stiffness[j], (*at_min)[j])) {
      flag = "on its lower bound K_min";
    } else if (at_max != nullptr && at_max->is_array() && j < at_max->size() &&
               stiffness[j].is_number() && Same(stiffness[j], (*at_max)[j])) {
      flag = "on its upper bound K_max";
    }
    row.push_back(flag);
    springs.push_back(row);
  }
  out << "springs:\n" << Table(springs, "  ");
  out << "indices: " << Indices(Member(result, "indices")) << "\n";
  const json& savings = Member(result, "savings_vs_rigid");
  out << "savings vs rigid: "
      << (savings.is_number() ? Num(json(100.0 * savings.get<double>()), "%.1f") + " %" : "-")
      << "\n";
  if (const json& s = Member(result, "savings_vs_sinusoid"); s.is_number()) {
    out << "savings vs the best sinusoid: " << Num(json(100.0 * s.get<double>()), "%.1f") << " %\n";
  }
  std::vector<std::vector<std::string>> comparison = {
      {"springs", "J1 [W²·s]", "J2 [N²·m²·s]", "JT [J]", "K [N·m/rad]"}};
  for (const json& entry : Member(result, "comparison")) {
    const json& indices = Member(entry, "indices");
    std::string ks;
    for (const json& k : Member(entry, "stiffness")) ks += (ks.empty() ? "" : " ") + Stiffness(k);
    comparison.push_back({Str(entry, "label"), Num(Member(indices, "J1")),
                          Num(Member(indices, "J2")), Num(Member(indices, "JT")), ks});
  }
  out << "comparison:\n" << Table(comparison, "  ");
  const json& warnings = Member(result, "warnings");
  if (warnings.is_array() && !warnings.empty()) {
    out << "warnings:\n";
    for (const json& w : warnings)
      out << "  ! " << (w.is_string() ? w.get<std::string>() : "") << "\n";
  }
  return out.str();
}

std::string TrajectoryCsv(const json& result) {
  const json& trajectory = Member(result, "trajectory");
  const json& q = Member(trajectory, "q");
  const std::vector<std::string> joints =
      JointColumns(Member(result, "joint_names"), q.is_array() ? q.size() : 0);
  return SeriesCsv(Member(trajectory, "t"),
                   {{"q", &q},
                    {"qd", &Member(trajectory, "qd")},
                    {"qdd", &Member(trajectory, "qdd")},
                    {"theta", &Member(trajectory, "theta")},
                    {"tau", &Member(trajectory, "tau")}},
                   joints);
}

std::string LocalTime(long long unix_ms) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ms / 1000);
  std::tm local{};
  localtime_r(&seconds, &local);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%S", &local);
  return buffer;
}

namespace {

std::string JobStatus(const json& job) {
  std::string status = Str(job, "status", "?");
  if (status == "failed") return "FAILED";
  return status;
}

std::vector<std::vector<std::string>> JobRows(const json& page) {
  std::vector<std::vector<std::string>> rows = {
      {"id", "status", "created", "index", "actuator", "trajectory", "savings", "name"}};
  for (const json& job : Member(page, "jobs")) {
    const json& created = Member(job, "created_ms");
    const json& savings = Member(job, "savings_vs_rigid");
    rows.push_back(
        {Str(job, "id"), JobStatus(job),
         created.is_number() ? LocalTime(created.get<long long>()) : "-", Str(job, "index", "-"),
         Str(job, "actuator", "-"), Str(job, "trajectory", "-"),
         savings.is_number() ? Num(json(100.0 * savings.get<double>()), "%.1f") + " %" : "-",
         Str(job, "name")});
  }
  return rows;
}

}  // namespace

std::string JobListSummary(const json& page) {
  std::string out = Table(JobRows(page), "");
  if (const std::string next = Str(page, "next"); !next.empty()) {
    out += "more: springtune list --before " + next + "\n";
  }
  return out;
}

std::string JobListCsv(const json& page) {
  std::string out;
  for (const auto& row : JobRows(page)) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c) {
      std::string cell = row[c];
      if (cell.find_first_of(",\"\n") != std::string::npos) {
        std::string quoted = "\"";
        for (char ch : cell) quoted += ch == '"' ? std::string("\"\"") : std::string(1, ch);
        cell = quoted + "\"";
      }
      line += (c ? "," : "") + cell;
    }
    out += line + "\n";
  }
  return out;
}

std::string ExecutionSummary(const json& execution) {
  std::ostringstream out;
  out << "execution " << Str(execution, "id") << " of job " << Str(execution, "job") << " on "
      << Str(execution, "driver") << ": " << Str(execution, "status");
  if (!Str(execution, "reason").empty()) out << " (" << Str(execution, "reason") << ")";
  out << "\n";
  const json& springs = Member(execution, "springs");
  std::string ks;
  for (const json& s : Member(springs, "springs")) {
    ks += (ks.empty() ? "" : " ") + Stiffness(Member(s, "stiffness"));
  }
  out << "springs: " << Str(springs, "set", "optimal") << (ks.empty() ? "" : " (K = " + ks + ")")
      << "\n";
  const json& report = Member(execution, "report");
  const json& predicted = Member(report, "predicted").is_null() ? Member(execution, "predicted")
                                                                : Member(report, "predicted");
  const json& measured = Member(report, "measured");
  std::vector<std::vector<std::string>> rows = {{"index", "measured", "predicted", "difference"}};
  for (const char* index : {"J1", "J2", "JT"}) {
    const json& m = Member(measured, index);
    const json& p = Member(predicted, index);
    std::string diff = "-";
    if (m.is_number() && p.is_number() && p.get<double>() != 0.0) {
      diff = Num(json(100.0 * (m.get<double>() / p.get<double>() - 1.0)), "%+.2f") + " %";
    }
    rows.push_back({index, Num(m), Num(p), diff});
  }
  out << Table(rows, "  ");
  if (const json& i_rms = Member(report, "i_rms"); i_rms.is_array() && !i_rms.empty()) {
    out << "I_RMS [A]:";
    double total = 0.0;
    for (const json& i : i_rms) {
      out << " " << Num(i);
      if (i.is_number()) total += i.get<double>();
    }
    out << " (total " << Num(json(total)) << ")\n";
  }
  if (const json& e = Member(report, "tracking_error"); e.is_array() && !e.empty()) {
    out << "tracking error RMS [rad]:";
    for (const json& x : e) out << " " << Num(x);
    out << "\n";
  }
  if (const json& w = Member(report, "waypoint_distance"); w.is_array() && !w.empty()) {
    out << "waypoint distance [m]:";
    for (const json& x : w) out << " " << Num(x);
    out << "\n";
  }
  return out.str();
}

std::string ExecutionCsv(const json& execution) {
  const json& report = Member(execution, "report");
  const json& predicted = Member(execution, "predicted");
  std::string out = "index,measured,predicted\n";
  for (const char* index : {"J1", "J2", "JT"}) {
    out += std::string(index) + "," + Full(Member(Member(report, "measured"), index)) + "," +
           Full(Member(predicted, index)) + "\n";
  }
  return out;
}

std::string TelemetryCsv(const json& telemetry) {
  const json& q = Member(telemetry, "q");
  const std::vector<std::string> joints = JointColumns(json(), q.is_array() ? q.size() : 0);
  return SeriesCsv(Member(telemetry, "t"),
                   {{"q", &q},
                    {"theta", &Member(telemetry, "theta")},
                    {"current", &Member(telemetry, "current")},
                    {"q_d", &Member(telemetry, "q_d")},
                    {"theta_d", &Member(telemetry, "theta_d")},
                    {"tau_d", &Member(telemetry, "tau_d")},
                    {"tau", &Member(telemetry, "tau")}},
                   joints);
}

std::string TelemetrySummary(const json& telemetry) {
  const json& t = Member(telemetry, "t");
  const json& q = Member(telemetry, "q");
  std::ostringstream out;
  out << "telemetry of execution " << Str(telemetry, "execution") << ": "
      << (t.is_array() ? t.size() : 0) << " samples of " << (q.is_array() ? q.size() : 0)
      << " joints";
  if (t.is_array() && !t.empty()) out << " over " << Num(t.back()) << " s";
  out << "\n";
  const json& q_d = Member(telemetry, "q_d");
  for (std::size_t j = 0; q.is_array() && j < q.size(); ++j) {
    double worst = 0.0;
    if (q_d.is_array() && j < q_d.size()) {
      for (std::size_t k = 0; k < q[j].size() && k < q_d[j].size(); ++k) {
        worst = std::max(worst, std::fabs(q[j][k].get<double>() - q_d[j][k].get<double>()));
      }
      out << "  joint " << j + 1 << ": max |q - q_d| = " << Num(json(worst)) << " rad\n";
    }
  }
  out << "(--csv for the samples)\n";
  return out.str();
}

std::optional<std::string> DidYouMean(const std::string& word,
                                      const std::vector<std::string>& known) {
  std::optional<std::string> best;
  std::size_t best_distance = 3;  // at most two edits
  for (const std::string& candidate : known) {
    std::vector<std::size_t> row(candidate.size() + 1);
    for (std::size_t j = 0; j <= candidate.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= word.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= candidate.size(); ++j) {
        const std::size_t up = row[j];
        row[j] = std::min(
            {row[j] + 1, row[j - 1] + 1, diagonal + (word[i - 1] == candidate[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    if (row[candidate.size()] < best_distance) {
      best_distance = row[candidate.size()];
      best = candidate;
    }
  }
  return best;
}

}  // namespace springtune::client
