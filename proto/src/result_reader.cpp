// The result document read back (result_reader.hpp). Members are read in the order a reader
// of a failed job's document needs: the trajectory first, so that an error document (or any
// result without samples) is named as such.
#include "springtune/proto/result_reader.hpp"

#include <cmath>
#include <cstdint>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "json_reader.hpp"
#include "result_fields.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto {
namespace {

using detail::Child;
using detail::Describe;
using detail::Expect;
using detail::Fail;
using detail::FormatNumber;
using detail::ReadArray;
using detail::ReadNumber;
using nlohmann::json;
namespace field = detail::result_field;

// A member of the result. Unknown members are not an error here: the reader holds only what is
// computed with, and the document has more (comparison, sweeps, solver, ...).
const json& Member(const json& object, const std::string& path, const char* key) {
  if (!object.is_object()) {
    Fail("type_error", path,
         (path.empty() ? std::string("the result") : path) + ": expected an object, got " +
             Describe(object));
  }
  const auto it = object.find(key);
  if (it == object.end()) {
    const std::string where = Child(path, key);
    Fail("missing_field", where, where + ": required field \"" + key + "\" is missing");
  }
  return *it;
}

std::string Entries(std::size_t n) { return std::to_string(n) + (n == 1 ? " entry" : " entries"); }

// A per-joint array must have one entry per joint of the trajectory.
void CheckJoints(const json& array, const std::string& path, int joints) {
  if (array.size() != static_cast<std::size_t>(joints)) {
    Fail("mismatch", path,
         path + ": expected " + Entries(static_cast<std::size_t>(joints)) +
             " (one per joint of /joint_names), got " + std::to_string(array.size()));
  }
}

// A number, or null for nullopt.
std::optional<double> NumberOrNull(const json& value, const std::string& path, const char* unit) {
  if (value.is_null()) return std::nullopt;
  return ReadNumber(value, path, unit);
}

// Joint-major sample rows, each of `*samples` finite numbers (set by the first row read when 0).
std::vector<std::vector<double>> ReadRows(const json& value, const std::string& path, int joints,
                                          const char* unit, std::size_t* samples,
                                          std::string* samples_from) {
  ReadArray(value, path);
  if (value.size() != static_cast<std::size_t>(joints)) {
    Fail("mismatch", path,
         path + ": expected " + std::to_string(joints) + " sample arrays (one per joint of " +
             Child("", field::kJointNames) + "), got " + std::to_string(value.size()));
  }
  // Sizes first: a wrong count is reported before a hundred thousand numbers are read.
  for (std::size_t j = 0; j < value.size(); ++j) {
    const std::string p = Child(path, j);
    const json& row = ReadArray(value[j], p);
    if (*samples == 0) {
      Expect(!row.empty(), p, "at least 1 sample", "an empty array");
      if (row.size() > static_cast<std::size_t>(kMaxOutputSamples)) {
        Fail("too_large", p,
             p + ": expected at most " + std::to_string(kMaxOutputSamples) + " samples, got " +
                 std::to_string(row.size()));
      }
      *samples = row.size();
      *samples_from = p;
    } else if (row.size() != *samples) {
      Fail("mismatch", p,
           p + ": expected " + std::to_string(*samples) + " samples (as many as " + *samples_from +
               "), got " + std::to_string(row.size()));
    }
  }
  std::vector<std::vector<double>> rows(value.size());
  for (std::size_t j = 0; j < value.size(); ++j) {
    const json& row = value[j];
    std::vector<double>& out = rows[j];
    out.reserve(row.size());
    for (std::size_t k = 0; k < row.size(); ++k) {
      const json& v = row[k];
      // Inline fast path: a result carries up to a hundred thousand samples per row.
      const bool plain =
          (v.is_number_float() || v.is_number_integer()) && std::isfinite(v.get<double>());
      out.push_back(plain ? v.get<double>() : ReadNumber(v, Child(Child(path, j), k), unit));
    }
  }
  return rows;
}

// The joint names, which count the joints every per-joint array of the result must have.
std::vector<std::string> ReadJointNames(const json& document) {
  const std::string path = Child("", field::kJointNames);
  const json& names = ReadArray(Member(document, "", field::kJointNames), path);
  Expect(!names.empty(), path, "at least 1 joint", "an empty array");
  if (names.size() > static_cast<std::size_t>(kMaxLinks)) {
    Fail("too_large", path,
         path + ": expected at most " + std::to_string(kMaxLinks) + " joints, got " +
             std::to_string(names.size()));
  }
  std::vector<std::string> out;
  out.reserve(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    out.push_back(detail::ReadString(names[j], Child(path, j)));
  }
  return out;
}

ResultTrajectory ReadTrajectory(const json& block, int joints) {
  const std::string path = Child("", field::kTrajectory);
  ResultTrajectory t;
  const std::string pp = Child(path, field::kPeriod);
  t.period = ReadNumber(Member(block, path, field::kPeriod), pp, "s");
  Expect(t.period > 0.0, pp, "a period > 0 s", FormatNumber(t.period));
  std::size_t samples = 0;
  std::string samples_from;
  t.theta = ReadRows(Member(block, path, field::kTheta), Child(path, field::kTheta), joints, "rad",
                     &samples, &samples_from);
  t.q = ReadRows(Member(block, path, field::kQ), Child(path, field::kQ), joints, "rad", &samples,
                 &samples_from);
  t.tau = ReadRows(Member(block, path, field::kTau), Child(path, field::kTau), joints, "N·m",
                   &samples, &samples_from);
  return t;
}

std::vector<std::optional<double>> ReadPerJoint(const json& value, const std::string& path,
                                                int joints, const char* unit) {
  ReadArray(value, path);
  CheckJoints(value, path, joints);
  std::vector<std::optional<double>> out;
  out.reserve(value.size());
  for (std::size_t j = 0; j < value.size(); ++j) {
    out.push_back(NumberOrNull(value[j], Child(path, j), unit));
  }
  return out;
}

ResultIndices ReadIndices(const json& value, const std::string& path) {
  ResultIndices out;
  out.J1 = NumberOrNull(Member(value, path, field::kJ1), Child(path, field::kJ1), "W²·s");
  out.J2 = NumberOrNull(Member(value, path, field::kJ2), Child(path, field::kJ2), "N²·m²·s");
  out.JT = NumberOrNull(Member(value, path, field::kJT), Child(path, field::kJT), "J");
  return out;
}

std::vector<ResultSprings> ReadComparison(const json& value, int joints) {
  const std::string path = Child("", field::kComparison);
  ReadArray(value, path);
  std::vector<ResultSprings> out;
  out.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    const std::string ep = Child(path, i);
    const json& entry = value[i];
    ResultSprings e;
    e.label = detail::ReadString(Member(entry, ep, field::kLabel), Child(ep, field::kLabel));
    e.stiffness = ReadPerJoint(Member(entry, ep, field::kStiffness), Child(ep, field::kStiffness),
                               joints, "N·m/rad");
    if (const auto it = entry.find(field::kPreload); it != entry.end() && !it->is_null()) {
      e.preload = ReadPerJoint(*it, Child(ep, field::kPreload), joints, "rad");
    }
    out.push_back(std::move(e));
  }
  return out;
}

int ReadIntegrationSamples(const json& value) {
  const std::string path = Child("", field::kIntegration);
  const std::string sp = Child(path, field::kSamples);
  const std::int64_t samples = detail::ReadInteger(Member(value, path, field::kSamples), sp);
  Expect(samples >= 1 && samples <= kMaxIntegrationSamples, sp,
         "a number of samples in [1, " + std::to_string(kMaxIntegrationSamples) + "]",
         std::to_string(samples));
  return static_cast<int>(samples);
}

// {period, joints: [{offset, cos, sin}]}, as many harmonics on every joint.
FourierTrajectory ReadFourier(const json& value, int joints) {
  const std::string path = Child("", field::kFourier);
  FourierTrajectory f;
  const std::string pp = Child(path, field::kPeriod);
  f.period = ReadNumber(Member(value, path, field::kPeriod), pp, "s");
  Expect(f.period > 0.0, pp, "a period > 0 s", FormatNumber(f.period));
  const std::string jp = Child(path, field::kJoints);
  const json& series = ReadArray(Member(value, path, field::kJoints), jp);
  CheckJoints(series, jp, joints);
  std::size_t harmonics = 0;
  std::string harmonics_from;
  for (int j = 0; j < joints; ++j) {
    const json& joint = series[static_cast<std::size_t>(j)];
    const std::string p = Child(jp, static_cast<std::size_t>(j));
    for (const char* key : {field::kCos, field::kSin}) {
      const json& c = ReadArray(Member(joint, p, key), Child(p, key));
      if (harmonics_from.empty()) {
        harmonics = c.size();
        harmonics_from = Child(p, key);
      } else if (c.size() != harmonics) {
        Fail("mismatch", Child(p, key),
             Child(p, key) + ": expected " + std::to_string(harmonics) + " coefficients (as " +
                 harmonics_from + "), got " + std::to_string(c.size()));
      }
    }
  }
  const auto n = static_cast<Eigen::Index>(joints);
  const auto h = static_cast<Eigen::Index>(harmonics);
  f.offset = Eigen::VectorXd::Zero(n);
  f.cos_coeff = Eigen::MatrixXd::Zero(n, h);
  f.sin_coeff = Eigen::MatrixXd::Zero(n, h);
  for (Eigen::Index j = 0; j < n; ++j) {
    const json& joint = series[static_cast<std::size_t>(j)];
    const std::string p = Child(jp, static_cast<std::size_t>(j));
    f.offset(j) = ReadNumber(Member(joint, p, field::kOffset), Child(p, field::kOffset), "rad");
    for (Eigen::Index k = 0; k < h; ++k) {
      const auto kk = static_cast<std::size_t>(k);
      f.cos_coeff(j, k) =
          ReadNumber(joint[field::kCos][kk], Child(Child(p, field::kCos), kk), "rad");
      f.sin_coeff(j, k) =
          ReadNumber(joint[field::kSin][kk], Child(Child(p, field::kSin), kk), "rad");
    }
  }
  return f;
}

ResultView ReadDocument(const json& document) {
  const std::string tp = Child("", field::kTrajectory);
  if (!document.is_object() || !document.contains(field::kTrajectory)) {
    Fail("missing_field", tp,
         tp + ": the result has no trajectory samples (only a succeeded job's result does)");
  }
  ResultView r;
  r.joint_names = ReadJointNames(document);
  const int joints = r.joints();
  r.trajectory = ReadTrajectory(Member(document, "", field::kTrajectory), joints);
  const std::string ap = Child("", field::kActuator);
  const bool pea =
      detail::ReadChoice(Member(document, "", field::kActuator), ap, {"sea", "pea"}) == 1;
  r.actuator = pea ? ActuatorType::kPea : ActuatorType::kSea;
  r.stiffness = ReadPerJoint(Member(document, "", field::kStiffness), Child("", field::kStiffness),
                             joints, "N·m/rad");
  const std::string pp = Child("", field::kPreload);
  const json& preload = Member(document, "", field::kPreload);
  // Null is a SEA's; whether the actuator wants preloads is for the reader of the view to say
  // (the dispatch compares the actuator with the task's first).
  if (!preload.is_null()) r.preload = ReadPerJoint(preload, pp, joints, "rad");
  r.indices = ReadIndices(Member(document, "", field::kIndices), Child("", field::kIndices));
  const std::string sp = Child("", field::kSavingsVsRigid);
  r.savings_vs_rigid = NumberOrNull(Member(document, "", field::kSavingsVsRigid), sp, "");
  r.comparison = ReadComparison(Member(document, "", field::kComparison), joints);
  r.integration_samples = ReadIntegrationSamples(Member(document, "", field::kIntegration));
  if (const auto it = document.find(field::kFourier); it != document.end() && !it->is_null()) {
    r.fourier = ReadFourier(*it, joints);
  }
  return r;
}

}  // namespace

ParsedResult ReadResult(const json& document) {
  ParsedResult parsed;
  try {
    parsed.result = ReadDocument(document);
  } catch (const detail::Failure& failure) {
    parsed.error = failure.error;
  } catch (const std::bad_alloc&) {
    parsed.error = Error{"too_large", "the result does not fit in memory", ""};
  } catch (const std::exception& e) {
    parsed.error =
        Error{"invalid_value", std::string("the result could not be read: ") + e.what(), ""};
  } catch (...) {
    parsed.error = Error{"invalid_value", "the result could not be read", ""};
  }
  return parsed;
}

json IndicesJson(const ResultIndices& indices) {
  const auto value = [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); };
  return {{field::kJ1, value(indices.J1)},
          {field::kJ2, value(indices.J2)},
          {field::kJT, value(indices.JT)}};
}

}  // namespace springtune::proto
