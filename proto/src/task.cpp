// Task document -> Task (task.hpp). One function per object of the schema, each reading its
// members in a fixed order and failing at the first problem with the member's JSON pointer;
// proto/README.md is the prose form of exactly these checks. The core's Validate() functions
// run last, as a second line behind these checks, so that a Task that parses is one the core
// accepts.
#include "springtune/proto/task.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <exception>
#include <new>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "json_reader.hpp"
#include "json_text.hpp"
#include "physical_bounds.hpp"
#include "plausibility.hpp"
#include "springtune/core/dynamics.hpp"
#include "springtune/core/kinematics.hpp"
#include "urdf_robot.hpp"

namespace springtune::proto {
namespace {

using detail::Child;
using detail::Describe;
using detail::Expect;
using detail::ExpectWithin;
using detail::Fail;
using detail::FormatNumber;
using detail::kMaxAngle;
using detail::kMaxDamping;
using detail::kMaxGearRatio;
using detail::kMaxInertia;
using detail::kMaxLength;
using detail::kMaxMass;
using detail::kMaxPeriod;
using detail::kMaxResistance;
using detail::kMaxStiffness;
using detail::kMaxTorqueConstant;
using detail::kMinPeriod;
using detail::kMinResistance;
using detail::ObjectReader;
using detail::ReadArray;
using detail::ReadChoice;
using detail::ReadNumber;
using nlohmann::json;

std::string Plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

int IntegerIn(const ObjectReader& r, const char* key, std::int64_t lo, std::int64_t hi,
              int fallback, const std::string& expected) {
  const auto v = r.OptionalInteger(key);
  if (!v) return fallback;
  Expect(*v >= lo && *v <= hi, r.PathOf(key), expected, std::to_string(*v));
  return static_cast<int>(*v);
}

// ---- robot ---------------------------------------------------------------------------------

ArmModel ParsePlanarRobot(const json& value) {
  const ObjectReader robot(value, "/robot", {"plane", "links"});
  ArmModel arm;
  arm.plane =
      ReadChoice(robot.Require("plane"), robot.PathOf("plane"), {"horizontal", "vertical"}) == 0
          ? Plane::kHorizontal
          : Plane::kVertical;
  const std::string links_path = robot.PathOf("links");
  const json& links = ReadArray(robot.Require("links"), links_path);
  Expect(!links.empty(), links_path, "at least 1 link", "an empty array");
  if (links.size() > static_cast<std::size_t>(kMaxLinks)) {
    Fail("too_large", links_path,
         links_path + ": expected at most " + std::to_string(kMaxLinks) + " links, got " +
             std::to_string(links.size()));
  }
  for (std::size_t j = 0; j < links.size(); ++j) {
    const ObjectReader r(links[j], Child(links_path, j),
                         {"length", "mass", "com", "inertia", "damping"});
    Link link;
    link.length = r.RequireNumber("length", "m");
    Expect(link.length > 0.0, r.PathOf("length"), "a length > 0 m", FormatNumber(link.length));
    ExpectWithin(link.length, kMaxLength, r.PathOf("length"), "a length", "m");
    link.mass = r.RequireNumber("mass", "kg");
    Expect(link.mass >= 0.0, r.PathOf("mass"), "a mass >= 0 kg", FormatNumber(link.mass));
    ExpectWithin(link.mass, kMaxMass, r.PathOf("mass"), "a mass", "kg");
    link.com = r.RequireNumber("com", "m");
    ExpectWithin(link.com, kMaxLength, r.PathOf("com"), "a centre-of-mass distance", "m");
    link.inertia = r.RequireNumber("inertia", "kg·m²");
    Expect(link.inertia >= 0.0, r.PathOf("inertia"), "an inertia >= 0 kg·m²",
           FormatNumber(link.inertia));
    ExpectWithin(link.inertia, kMaxInertia, r.PathOf("inertia"), "an inertia", "kg·m²");
    link.damping = r.RequireNumber("damping", "N·m·s/rad");
    Expect(link.damping >= 0.0, r.PathOf("damping"), "a damping >= 0 N·m·s/rad",
           FormatNumber(link.damping));
    ExpectWithin(link.damping, kMaxDamping, r.PathOf("damping"), "a damping", "N·m·s/rad");
    arm.links.push_back(link);
  }
  return arm;
}

// A planar arm ("plane" + "links") or a spatial chain in URDF ("urdf", urdf_robot.hpp).
RobotModel ParseRobot(const json& value, std::vector<std::string>* warnings) {
  if (detail::IsUrdfRobot(value)) return detail::ReadUrdfRobot(value, warnings);
  return RobotModel(ParsePlanarRobot(value));
}

// What a per-joint array must match, for messages.
std::string JointsOf(const RobotModel& robot) {
  return robot.is_planar() ? "one per link of /robot/links"
                           : "one per actuated joint of the URDF chain";
}

// ---- actuator ------------------------------------------------------------------------------

MotorModel ParseMotor(const json& value, const std::string& path) {
  const ObjectReader r(value, path, {"resistance", "torque_constant", "gear_ratio", "recovery"});
  MotorModel m;
  m.resistance = r.RequireNumber("resistance", "Ω");
  Expect(m.resistance >= kMinResistance, r.PathOf("resistance"),
         "a resistance of at least " + FormatNumber(kMinResistance) +
             " Ω (the physical bounds of proto/README.md: without it the JT-optimal spring is "
             "undetermined)",
         FormatNumber(m.resistance));
  ExpectWithin(m.resistance, kMaxResistance, r.PathOf("resistance"), "a resistance", "Ω");
  m.torque_constant = r.RequireNumber("torque_constant", "N·m/A");
  Expect(m.torque_constant > 0.0, r.PathOf("torque_constant"), "a torque constant > 0 N·m/A",
         FormatNumber(m.torque_constant));
  ExpectWithin(m.torque_constant, kMaxTorqueConstant, r.PathOf("torque_constant"),
               "a torque constant", "N·m/A");
  m.gear_ratio = r.RequireNumber("gear_ratio", "");
  Expect(m.gear_ratio > 0.0, r.PathOf("gear_ratio"), "a gear ratio > 0",
         FormatNumber(m.gear_ratio));
  ExpectWithin(m.gear_ratio, kMaxGearRatio, r.PathOf("gear_ratio"), "a gear ratio", "");
  m.recovery = r.RequireNumber("recovery", "");
  Expect(m.recovery >= 0.0 && m.recovery <= 1.0, r.PathOf("recovery"),
         "a recovered share of braking power in [0, 1]", FormatNumber(m.recovery));
  return m;
}

void ParseStiffness(const json& value, const std::string& path, bool sea, JointActuator* a) {
  const ObjectReader r(value, path, {"min", "max", "catalogue"});
  a->k_min = r.RequireNumber("min", "N·m/rad");
  ExpectWithin(a->k_min, kMaxStiffness, r.PathOf("min"), "a stiffness", "N·m/rad");
  if (sea) {
    Expect(a->k_min > 0.0, r.PathOf("min"),
           "a stiffness min > 0 N·m/rad for a SEA (K = 0 disconnects the motor from the link)",
           FormatNumber(a->k_min));
  } else {
    Expect(a->k_min >= 0.0, r.PathOf("min"), "a stiffness min >= 0 N·m/rad",
           FormatNumber(a->k_min));
  }
  if (const auto max = r.OptionalNumber("max", "N·m/rad")) {
    Expect(*max >= a->k_min, r.PathOf("max"),
           "a stiffness max >= min (" + FormatNumber(a->k_min) + " N·m/rad)", FormatNumber(*max));
    ExpectWithin(*max, kMaxStiffness, r.PathOf("max"), "a stiffness", "N·m/rad");
    a->k_max = *max;
  }
  if (const json* catalogue = r.Find("catalogue")) {
    const std::string cpath = r.PathOf("catalogue");
    ReadArray(*catalogue, cpath);
    Expect(!catalogue->empty(), cpath, "at least 1 stiffness value", "an empty array");
    if (catalogue->size() > static_cast<std::size_t>(kMaxCatalogue)) {
      Fail("too_large", cpath,
           cpath + ": expected at most " + std::to_string(kMaxCatalogue) + " values, got " +
               std::to_string(catalogue->size()));
    }
    for (std::size_t i = 0; i < catalogue->size(); ++i) {
      const std::string p = Child(cpath, i);
      const double k = ReadNumber((*catalogue)[i], p, "N·m/rad");
      Expect(sea ? k > 0.0 : k >= 0.0, p,
             sea ? "a stiffness > 0 N·m/rad" : "a stiffness >= 0 N·m/rad", FormatNumber(k));
      ExpectWithin(k, kMaxStiffness, p, "a stiffness", "N·m/rad");
      a->catalogue.push_back(k);
    }
  }
}

// Both bounds are required: with an unbounded preload the best PEA can be a vanishing spring
// with an infinite rest angle (K -> 0, K q_e finite), which no lab can build.
void ParsePreload(const json& value, const std::string& path, JointActuator* a) {
  const ObjectReader r(value, path, {"min", "max"});
  a->preload_min = r.RequireNumber("min", "rad");
  ExpectWithin(a->preload_min, kMaxAngle, r.PathOf("min"), "a preload", "rad");
  a->preload_max = r.RequireNumber("max", "rad");
  ExpectWithin(a->preload_max, kMaxAngle, r.PathOf("max"), "a preload", "rad");
  Expect(a->preload_max >= a->preload_min, r.PathOf("max"),
         "a preload max >= min (" + FormatNumber(a->preload_min) + " rad)",
         FormatNumber(a->preload_max));
}

Actuation ParseActuator(const json& value, int dof) {
  const ObjectReader actuator(value, "/actuator", {"type", "joints"});
  Actuation actuation;
  const bool sea =
      ReadChoice(actuator.Require("type"), actuator.PathOf("type"), {"sea", "pea"}) == 0;
  actuation.type = sea ? ActuatorType::kSea : ActuatorType::kPea;
  const std::string joints_path = actuator.PathOf("joints");
  const json& joints = ReadArray(actuator.Require("joints"), joints_path);
  if (joints.size() != static_cast<std::size_t>(dof)) {
    Fail("mismatch", joints_path,
         joints_path + ": expected " + Plural(dof, "joint", "joints") +
             " (one per joint of the robot), got " + std::to_string(joints.size()));
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const ObjectReader r(joints[j], Child(joints_path, j),
                         {"motor_inertia", "stiffness", "preload", "motor"});
    JointActuator a;
    a.motor_inertia = r.RequireNumber("motor_inertia", "kg·m²");
    Expect(a.motor_inertia >= 0.0, r.PathOf("motor_inertia"), "a motor inertia >= 0 kg·m²",
           FormatNumber(a.motor_inertia));
    ExpectWithin(a.motor_inertia, kMaxInertia, r.PathOf("motor_inertia"), "a motor inertia",
                 "kg·m²");
    ParseStiffness(r.Require("stiffness"), r.PathOf("stiffness"), sea, &a);
    if (const json* preload = r.Find("preload")) {
      if (sea) {
        Fail("invalid_value", r.PathOf("preload"),
             r.PathOf("preload") +
                 ": preload applies to \"pea\" actuators only (the spring of a SEA sits between "
                 "motor and link and has no preload); /actuator/type is \"sea\"");
      }
      ParsePreload(*preload, r.PathOf("preload"), &a);
    } else if (!sea) {
      Fail("missing_field", r.PathOf("preload"),
           r.PathOf("preload") +
               ": a \"pea\" joint needs its preload range {\"min\", \"max\"} "
               "in rad (the spring's rest angle q_e)");
    }
    if (const json* motor = r.Find("motor")) a.motor = ParseMotor(*motor, r.PathOf("motor"));
    actuation.joints.push_back(std::move(a));
  }
  return actuation;
}

// ---- trajectory ----------------------------------------------------------------------------

double ParsePeriod(const ObjectReader& r) {
  const double period = r.RequireNumber("period", "s");
  Expect(period > 0.0, r.PathOf("period"), "a period > 0 s", FormatNumber(period));
  Expect(period >= kMinPeriod && period <= kMaxPeriod, r.PathOf("period"),
         "a period in [" + FormatNumber(kMinPeriod) + ", " + FormatNumber(kMaxPeriod) +
             "] s (the physical bounds of proto/README.md)",
         FormatNumber(period));
  return period;
}

// A harmonic coefficient list ("cos" or "sin"), nullopt when absent.
std::optional<std::vector<double>> ParseCoefficients(const ObjectReader& r, const char* key) {
  const json* v = r.Find(key);
  if (v == nullptr) return std::nullopt;
  const std::string path = r.PathOf(key);
  ReadArray(*v, path);
  if (v->size() > static_cast<std::size_t>(kMaxHarmonics)) {
    Fail("too_large", path,
         path + ": expected at most " + std::to_string(kMaxHarmonics) + " harmonics, got " +
             std::to_string(v->size()));
  }
  std::vector<double> out;
  out.reserve(v->size());
  for (std::size_t k = 0; k < v->size(); ++k) {
    out.push_back(ReadNumber((*v)[k], Child(path, k), "rad"));
    ExpectWithin(out.back(), kMaxAngle, Child(path, k), "a harmonic amplitude", "rad");
  }
  return out;
}

FourierTrajectory ParseFourier(const json& value, const std::string& path, int dof) {
  const ObjectReader r(value, path, {"period", "joints"});
  FourierTrajectory traj;
  traj.period = ParsePeriod(r);
  const std::string joints_path = r.PathOf("joints");
  const json& joints = ReadArray(r.Require("joints"), joints_path);
  if (joints.size() != static_cast<std::size_t>(dof)) {
    Fail("mismatch", joints_path,
         joints_path + ": expected " + Plural(dof, "joint", "joints") +
             " (one per joint of the robot), got " + std::to_string(joints.size()));
  }
  std::vector<double> offsets;
  std::vector<std::vector<double>> cosines, sines;
  std::size_t harmonics = 0;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const ObjectReader jr(joints[j], Child(joints_path, j), {"offset", "cos", "sin"});
    offsets.push_back(jr.RequireNumber("offset", "rad"));
    ExpectWithin(offsets.back(), kMaxAngle, jr.PathOf("offset"), "an offset", "rad");
    auto c = ParseCoefficients(jr, "cos");
    auto s = ParseCoefficients(jr, "sin");
    // Either list may be left out (a pure cosine or sine series); given both, they must pair up.
    if (c && s && c->size() != s->size()) {
      Fail("mismatch", jr.PathOf("sin"),
           jr.PathOf("sin") + ": expected as many sin as cos coefficients (" +
               std::to_string(c->size()) + "), got " + std::to_string(s->size()));
    }
    if (!c) c.emplace(s ? s->size() : 0, 0.0);
    if (!s) s.emplace(c->size(), 0.0);
    harmonics = std::max(harmonics, c->size());
    cosines.push_back(std::move(*c));
    sines.push_back(std::move(*s));
  }
  traj.offset = Eigen::Map<const Eigen::VectorXd>(offsets.data(), dof);
  traj.cos_coeff = Eigen::MatrixXd::Zero(dof, static_cast<Eigen::Index>(harmonics));
  traj.sin_coeff = Eigen::MatrixXd::Zero(dof, static_cast<Eigen::Index>(harmonics));
  for (int j = 0; j < dof; ++j) {
    for (std::size_t k = 0; k < cosines[j].size(); ++k) {
      traj.cos_coeff(j, static_cast<Eigen::Index>(k)) = cosines[j][k];
      traj.sin_coeff(j, static_cast<Eigen::Index>(k)) = sines[j][k];
    }
  }
  return traj;
}

FourierTrajectory ParseSamples(const json& value, const std::string& path, int dof) {
  const ObjectReader r(value, path, {"period", "q", "max_harmonic"});
  const double period = ParsePeriod(r);
  const std::string q_path = r.PathOf("q");
  const json& q = ReadArray(r.Require("q"), q_path);
  if (q.size() != static_cast<std::size_t>(dof)) {
    Fail("mismatch", q_path,
         q_path + ": expected " + Plural(dof, "sample array", "sample arrays") +
             " (one per joint of the robot), got " + std::to_string(q.size()));
  }
  // Sizes first: a wrong count is reported before a million numbers are read.
  std::size_t n = 0;
  for (std::size_t j = 0; j < q.size(); ++j) {
    const std::string p = Child(q_path, j);
    const json& row = ReadArray(q[j], p);
    if (j == 0) {
      Expect(row.size() >= static_cast<std::size_t>(kMinSamples), p,
             "at least " + std::to_string(kMinSamples) + " samples of one period",
             row.empty() ? "an empty array" : Plural(row.size(), "sample", "samples"));
      if (row.size() > static_cast<std::size_t>(kMaxSamples)) {
        Fail("too_large", p,
             p + ": expected at most " + std::to_string(kMaxSamples) + " samples, got " +
                 std::to_string(row.size()));
      }
      n = row.size();
    } else if (row.size() != n) {
      Fail("mismatch", p,
           p + ": expected " + std::to_string(n) + " samples (as many as " + Child(q_path, 0) +
               "), got " + std::to_string(row.size()));
    }
  }
  const int samples = static_cast<int>(n);
  const int resolved = MaxResolvedHarmonic(samples);
  // By default every harmonic the samples resolve, but no more than a Fourier trajectory may
  // have: the solver's cost grows with harmonics times grid points, and a million samples of a
  // physical motion carry nothing but noise above harmonic 200.
  int max_harmonic = std::min(resolved, kMaxHarmonics);
  if (const auto h = r.OptionalInteger("max_harmonic")) {
    const std::string hp = r.PathOf("max_harmonic");
    if (*h < 1) {
      Fail("out_of_range", hp,
           hp + ": expected a harmonic >= 1 (leave max_harmonic out to keep every harmonic), got " +
               std::to_string(*h));
    }
    if (*h > resolved) {
      Fail("out_of_range", hp,
           hp + ": too few samples for the harmonics: " + std::to_string(samples) +
               " samples per period resolve harmonics up to (N - 1) / 2 = " +
               std::to_string(resolved) + ", got max_harmonic " + std::to_string(*h) +
               " (give at least " + std::to_string(2 * *h + 1) +
               " samples or a lower max_harmonic)");
    }
    if (*h > kMaxHarmonics) {
      Fail("too_large", hp,
           hp + ": expected at most " + std::to_string(kMaxHarmonics) + " harmonics, got " +
               std::to_string(*h));
    }
    max_harmonic = static_cast<int>(*h);
  }
  Eigen::MatrixXd matrix(dof, samples);
  for (int j = 0; j < dof; ++j) {
    const json& row = q[j];
    const std::string p = Child(q_path, j);
    for (int k = 0; k < samples; ++k) {
      const json& v = row[k];
      // Inline fast path: this loop may read millions of values.
      if (v.is_number_float() || v.is_number_integer()) {
        const double x = v.get<double>();
        if (std::fabs(x) <= kMaxAngle) {
          matrix(j, k) = x;
          continue;
        }
      }
      matrix(j, k) = ReadNumber(v, Child(p, k), "rad");
      ExpectWithin(matrix(j, k), kMaxAngle, Child(p, k), "a joint angle", "rad");
    }
  }
  try {
    return FourierFromSamples(period, matrix, max_harmonic);
  } catch (const std::invalid_argument& e) {
    Fail("invalid_value", path, path + ": " + e.what());
  }
}

// ---- trajectory.optimize -------------------------------------------------------------------

std::string Values(const double* v, int n, const char* unit) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i == 0 ? "" : ", ") + FormatNumber(v[i]);
  return out + "] " + unit;
}

std::string Values(const Eigen::VectorXd& v) {
  return Values(v.data(), static_cast<int>(v.size()), "rad");
}

std::string Values(const Eigen::Vector3d& p, int dims) { return Values(p.data(), dims, "m"); }

// {"time", "q" | "point" (+ "elbow"), "rest"}.
Waypoint ParseWaypoint(const json& value, const std::string& path, const RobotModel& robot,
                       double period) {
  const ObjectReader r(value, path, {"time", "q", "point", "elbow", "rest"});
  const int dof = robot.dof();
  const int dims = robot.point_dimension();
  const bool two_link = robot.is_planar() && dof == 2;
  Waypoint w;
  w.time = r.RequireNumber("time", "s");
  Expect(w.time >= 0.0 && w.time < period, r.PathOf("time"),
         "a time in [0, period) = [0, " + FormatNumber(period) + ") s", FormatNumber(w.time));
  const json* q = r.Find("q");
  const json* point = r.Find("point");
  if (q == nullptr && point == nullptr) {
    Fail("missing_field", path,
         path +
             ": expected exactly one of \"q\" (the joint angles, rad) and \"point\" (the "
             "end effector's " +
             (dims == 2 ? std::string("[x, y]") : std::string("[x, y, z]")) + ", m), got none");
  }
  if (q != nullptr && point != nullptr) {
    Fail("invalid_value", path, path + ": expected exactly one of \"q\" and \"point\", got both");
  }
  if (q != nullptr) {
    const std::string qp = r.PathOf("q");
    ReadArray(*q, qp);
    if (q->size() != static_cast<std::size_t>(dof)) {
      Fail("mismatch", qp,
           qp + ": expected " + Plural(dof, "joint angle", "joint angles") + " (" +
               JointsOf(robot) + "), got " + std::to_string(q->size()));
    }
    Eigen::VectorXd angles(dof);
    for (int j = 0; j < dof; ++j) {
      angles(j) = ReadNumber((*q)[j], Child(qp, j), "rad");
      ExpectWithin(angles(j), kMaxAngle, Child(qp, j), "a joint angle", "rad");
    }
    w.q = std::move(angles);
  } else {
    const std::string pp = r.PathOf("point");
    if (robot.is_planar() && dof == 1) {
      Fail("invalid_value", pp,
           pp + ": a one-link arm has no inverse kinematics (its end effector can only move on "
                "a circle); give the joint angle as \"q\" instead");
    }
    if (!robot.is_planar() && dof < 3) {
      Fail("invalid_value", pp,
           pp + ": a spatial chain of " + Plural(dof, "joint", "joints") +
               " cannot be placed at an arbitrary point [x, y, z]; give the joint angles as "
               "\"q\" instead");
    }
    ReadArray(*point, pp);
    if (dims == 2) {
      Expect(point->size() == 2, pp, "an end-effector point [x, y] of 2 numbers (m)",
             Describe(*point));
    } else {
      Expect(point->size() == 3, pp,
             "a tip point [x, y, z] of 3 numbers (m, the tip frame's origin in the root frame)",
             Describe(*point));
    }
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int c = 0; c < dims; ++c) {
      p(c) = ReadNumber((*point)[c], Child(pp, c), "m");
      ExpectWithin(p(c), kMaxLength, Child(pp, c), "a coordinate", "m");
    }
    w.point = p;
  }
  const std::string ep = r.PathOf("elbow");
  if (const json* elbow = r.Find("elbow")) {
    if (q != nullptr) {
      Fail("invalid_value", ep,
           ep + ": \"elbow\" chooses the inverse kinematics of a \"point\" waypoint; this "
                "waypoint gives its joint angles \"q\"");
    }
    if (!two_link) {
      Fail("invalid_value", ep,
           ep +
               ": \"elbow\" applies to planar two-link arms only (their closed-form inverse "
               "kinematics has two branches); this " +
               (robot.is_planar() ? "arm has " + Plural(dof, "link", "links") + ", whose"
                                  : std::string("URDF robot's")) +
               " \"point\" waypoints are constraints of the optimisation");
    }
    w.elbow = ReadChoice(*elbow, ep, {"up", "down"}) == 0 ? Elbow::kUp : Elbow::kDown;
  } else if (point != nullptr && two_link) {
    Fail("missing_field", ep,
         ep + ": a \"point\" waypoint of a two-link arm needs its elbow branch, \"up\" or "
              "\"down\" (the arm reaches the point in two configurations)");
  }
  if (const json* rest = r.Find("rest")) w.rest = detail::ReadBoolean(*rest, r.PathOf("rest"));
  return w;
}

[[noreturn]] void FailContradiction(const std::string& path, std::size_t first, std::size_t second,
                                    double time, const std::string& why) {
  const std::string tp = Child(Child(path, second), "time");
  Fail("invalid_value", tp,
       tp + ": contradictory waypoints: waypoints " + std::to_string(first + 1) + " and " +
           std::to_string(second + 1) + " are both at t = " + FormatNumber(time) +
           " s but ask for " + why);
}

// Two waypoints at the same time must ask for the same configuration: core's
// FindWaypointConflict, with its tolerances, on the waypoints as written (ResolveWaypoints
// applies the same check). What needs inverse kinematics or the joint limits to see is left to
// the core's ResolveWaypoints (error "infeasible").
void CheckContradictions(const std::vector<Waypoint>& waypoints, const std::string& path,
                         const RobotModel& robot, double period) {
  const int dims = robot.point_dimension();
  for (std::size_t i = 1; i < waypoints.size(); ++i) {
    const Waypoint& b = waypoints[i];
    for (std::size_t k = 0; k < i; ++k) {
      const Waypoint& a = waypoints[k];
      std::string why;
      switch (FindWaypointConflict(robot, period, a, b)) {
        case WaypointConflict::kNone:
          break;
        case WaypointConflict::kJointAngles:
          why = "q " + Values(*a.q) + " and q " + Values(*b.q);
          break;
        case WaypointConflict::kPoints:
          why = "point " + Values(*a.point, dims) + " and point " + Values(*b.point, dims);
          break;
        case WaypointConflict::kElbow:
          why = "the same point with elbow \"up\" and elbow \"down\"";
          break;
        case WaypointConflict::kJointsAndPoint: {
          const Waypoint& joint = a.q ? a : b;
          const Waypoint& cartesian = a.q ? b : a;
          const Eigen::Vector3d p = TipPosition(robot, *joint.q);
          why = "q " + Values(*joint.q) + " (end effector at " + Values(p, dims) + ") and point " +
                Values(*cartesian.point, dims);
          break;
        }
        case WaypointConflict::kJointsOnOtherBranch: {
          const Waypoint& joint = a.q ? a : b;
          const Waypoint& cartesian = a.q ? b : a;
          why = "q " + Values(*joint.q) + " and point " + Values(*cartesian.point, dims) +
                " with elbow \"" + (cartesian.elbow == Elbow::kUp ? "up" : "down") +
                "\", whose q is on the other elbow branch";
          break;
        }
      }
      if (!why.empty()) FailContradiction(path, k, i, b.time, why);
    }
  }
}

std::vector<JointLimit> ParseJointLimits(const json& value, const std::string& path, int dof) {
  ReadArray(value, path);
  if (value.size() != static_cast<std::size_t>(dof)) {
    Fail("mismatch", path,
         path + ": expected " + Plural(dof, "joint limit", "joint limits") +
             " (one per joint of the robot), got " + std::to_string(value.size()));
  }
  std::vector<JointLimit> limits;
  for (std::size_t j = 0; j < value.size(); ++j) {
    const ObjectReader r(value[j], Child(path, j), {"min", "max"});
    JointLimit limit;
    limit.min = r.RequireNumber("min", "rad");
    limit.max = r.RequireNumber("max", "rad");
    Expect(limit.max > limit.min, r.PathOf("max"),
           "a joint limit max > min (" + FormatNumber(limit.min) + " rad)",
           FormatNumber(limit.max));
    limits.push_back(limit);
  }
  return limits;
}

// torque_limit / speed_limit: one bound per joint, > 0, null for none (+inf); empty when absent.
std::vector<double> ParseBounds(const ObjectReader& r, const char* key, const std::string& what,
                                int dof) {
  const json* value = r.Find(key);
  if (value == nullptr) return {};
  const std::string path = r.PathOf(key);
  ReadArray(*value, path);
  if (value->size() != static_cast<std::size_t>(dof)) {
    Fail("mismatch", path,
         path + ": expected " + Plural(dof, "limit", "limits") +
             " (one per joint of the robot; null for none), got " + std::to_string(value->size()));
  }
  std::vector<double> bounds;
  for (std::size_t j = 0; j < value->size(); ++j) {
    const std::string p = Child(path, j);
    if ((*value)[j].is_null()) {
      bounds.push_back(kInfinity);
      continue;
    }
    const double x = ReadNumber((*value)[j], p, "");
    Expect(x > 0.0, p, what + " (null: no limit)", FormatNumber(x));
    bounds.push_back(x);
  }
  return bounds;
}

// harmonics / max_harmonics: 1..kMaxOptimizeHarmonics.
std::optional<int> ParseHarmonicCount(const ObjectReader& r, const char* key) {
  const auto h = r.OptionalInteger(key);
  if (!h) return std::nullopt;
  const std::string p = r.PathOf(key);
  Expect(*h >= 1, p, "a number of harmonics >= 1", std::to_string(*h));
  if (*h > kMaxOptimizeHarmonics) {
    Fail("too_large", p,
         p + ": expected at most " + std::to_string(kMaxOptimizeHarmonics) + " harmonics, got " +
             std::to_string(*h));
  }
  return static_cast<int>(*h);
}

void ParseSolver(const json& value, const std::string& path, OptimizeOptions* o) {
  const ObjectReader r(value, path, {"max_iterations", "tolerance", "time_limit"});
  o->max_iterations = IntegerIn(r, "max_iterations", 1, kMaxSolverIterations, o->max_iterations,
                                "an integer in [1, " + std::to_string(kMaxSolverIterations) + "]");
  if (const auto tolerance = r.OptionalNumber("tolerance", "")) {
    Expect(*tolerance >= kMinSolverTolerance && *tolerance <= kMaxSolverTolerance,
           r.PathOf("tolerance"),
           "a tolerance in [" + FormatNumber(kMinSolverTolerance) + ", " +
               FormatNumber(kMaxSolverTolerance) + "]",
           FormatNumber(*tolerance));
    o->tolerance = *tolerance;
  }
  if (const auto limit = r.OptionalNumber("time_limit", "s")) {
    Expect(*limit > 0.0 && *limit <= kMaxTimeLimit, r.PathOf("time_limit"),
           "a time limit > 0 s and <= " + FormatNumber(kMaxTimeLimit) + " s (one day)",
           FormatNumber(*limit));
    o->time_limit_s = *limit;
  }
}

void ParseOptimize(const json& value, const std::string& path, const RobotModel& arm, Task* task) {
  const ObjectReader r(value, path,
                       {"period", "waypoints", "joint_limits", "torque_limit", "speed_limit",
                        "harmonics", "max_harmonics", "samples", "solver"});
  const int dof = arm.dof();
  TrajectoryTask& t = task->optimize_task;
  t.period = ParsePeriod(r);

  const std::string wpath = r.PathOf("waypoints");
  const json& waypoints = ReadArray(r.Require("waypoints"), wpath);
  Expect(!waypoints.empty(), wpath, "at least 1 waypoint", "an empty array");
  if (waypoints.size() > static_cast<std::size_t>(kMaxWaypoints)) {
    Fail("too_large", wpath,
         wpath + ": expected at most " + std::to_string(kMaxWaypoints) + " waypoints, got " +
             std::to_string(waypoints.size()));
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    t.waypoints.push_back(ParseWaypoint(waypoints[i], Child(wpath, i), arm, t.period));
  }
  CheckContradictions(t.waypoints, wpath, arm, t.period);

  if (const json* limits = r.Find("joint_limits")) {
    t.joint_limits = ParseJointLimits(*limits, r.PathOf("joint_limits"), dof);
  } else if (!arm.is_planar()) {
    // The URDF's position limits, unless the task gives its own.
    bool any = false;
    for (const RobotBody& b : arm.bodies) {
      t.joint_limits.push_back({b.lower, b.upper});
      any = any || std::isfinite(b.lower) || std::isfinite(b.upper);
    }
    if (!any) t.joint_limits.clear();
  }
  t.torque_limit = ParseBounds(r, "torque_limit", "a motor torque limit > 0 N·m", dof);
  t.speed_limit = ParseBounds(r, "speed_limit", "a motor speed limit > 0 rad/s", dof);

  OptimizeOptions& o = task->optimize_options;
  const std::optional<int> harmonics = ParseHarmonicCount(r, "harmonics");
  const std::optional<int> max_harmonics = ParseHarmonicCount(r, "max_harmonics");
  o.harmonics = harmonics.value_or(0);  // 0: automatic
  if (max_harmonics) {
    if (harmonics) {
      Expect(*max_harmonics >= *harmonics, r.PathOf("max_harmonics"),
             "max_harmonics >= harmonics (" + std::to_string(*harmonics) + ")",
             std::to_string(*max_harmonics));
    }
    o.max_harmonics = *max_harmonics;
  } else if (harmonics) {
    o.max_harmonics = std::max(o.max_harmonics, *harmonics);
  }
  if (const auto samples = r.OptionalInteger("samples")) {
    Expect(*samples == 0 || (*samples >= kMinOptimizeSamples && *samples <= kMaxOptimizeSamples),
           r.PathOf("samples"),
           "0 (automatic) or an integer in [" + std::to_string(kMinOptimizeSamples) + ", " +
               std::to_string(kMaxOptimizeSamples) + "]",
           std::to_string(*samples));
    o.samples = static_cast<int>(*samples);
  }
  if (const json* solver = r.Find("solver")) ParseSolver(*solver, r.PathOf("solver"), &o);

  // The core's own check of the options, the last line.
  const std::string problem = o.Validate();
  if (!problem.empty()) Fail("invalid_value", path, path + ": " + problem);
}

void ParseTrajectory(const json& value, const RobotModel& arm, Task* task) {
  const int dof = arm.dof();
  const ObjectReader r(value, "/trajectory", {"fourier", "samples", "optimize"});
  std::vector<std::string> given;
  for (const char* kind : {"fourier", "samples", "optimize"}) {
    if (r.Find(kind) != nullptr) given.emplace_back(kind);
  }
  if (given.empty()) {
    Fail("missing_field", r.path(),
         r.path() + ": expected exactly one of \"fourier\", \"samples\", \"optimize\", got none");
  }
  if (given.size() > 1) {
    Fail("invalid_value", r.path(),
         r.path() + ": expected exactly one of \"fourier\", \"samples\", \"optimize\", got \"" +
             given[0] + "\" and \"" + given[1] + "\"");
  }
  const std::string path = r.PathOf(given[0]);
  if (given[0] == "fourier") {
    task->kind = Task::Kind::kFourier;
    task->trajectory = ParseFourier(*r.Find("fourier"), path, dof);
  } else if (given[0] == "samples") {
    task->kind = Task::Kind::kSamples;
    task->trajectory = ParseSamples(*r.Find("samples"), path, dof);
  } else {
    const json& optimize = *r.Find("optimize");
    if (!optimize.is_object()) {
      Fail("type_error", path, path + ": expected an object, got " + Describe(optimize));
    }
    // Documents from text are already depth-limited; this refuses documents built in memory
    // that nest deeper (as the text reader would) before anything walks them.
    if (detail::DeeperThan(optimize, kMaxNestingDepth)) {
      Fail("too_large", path,
           path + ": nests deeper than " + std::to_string(kMaxNestingDepth) + " levels");
    }
    task->kind = Task::Kind::kOptimize;
    ParseOptimize(optimize, path, arm, task);
  }
}

// ---- output, integration, name -------------------------------------------------------------

void ParseOutput(const json& value, Task* task) {
  const ObjectReader r(value, "/output", {"samples", "sweep_points"});
  task->output_samples =
      IntegerIn(r, "samples", kMinOutputSamples, kMaxOutputSamples, task->output_samples,
                "an integer in [" + std::to_string(kMinOutputSamples) + ", " +
                    std::to_string(kMaxOutputSamples) + "]");
  task->stiffness_options.sweep_points =
      IntegerIn(r, "sweep_points", 0, kMaxSweepPoints, task->stiffness_options.sweep_points,
                "an integer in [0, " + std::to_string(kMaxSweepPoints) + "]");
}

void ParseIntegration(const json& value, Task* task) {
  const ObjectReader r(value, "/integration", {"samples", "tolerance", "time_limit"});
  StiffnessOptions& o = task->stiffness_options;
  if (const auto samples = r.OptionalInteger("samples")) {
    Expect(
        *samples == 0 || (*samples >= kMinIntegrationSamples && *samples <= kMaxIntegrationSamples),
        r.PathOf("samples"),
        "0 (automatic) or an integer in [" + std::to_string(kMinIntegrationSamples) + ", " +
            std::to_string(kMaxIntegrationSamples) + "]",
        std::to_string(*samples));
    o.integration_samples = static_cast<int>(*samples);  // a fixed grid: no doubling
  }
  if (const auto tolerance = r.OptionalNumber("tolerance", "")) {
    Expect(*tolerance >= kMinTolerance && *tolerance <= kMaxTolerance, r.PathOf("tolerance"),
           "a relative tolerance in [" + FormatNumber(kMinTolerance) + ", " +
               FormatNumber(kMaxTolerance) + "]",
           FormatNumber(*tolerance));
    o.convergence_tolerance = *tolerance;
  }
  if (const auto limit = r.OptionalNumber("time_limit", "s")) {
    Expect(*limit > 0.0 && *limit <= 86400.0, r.PathOf("time_limit"),
           "a time limit in (0, 86400] s", FormatNumber(*limit));
    o.time_limit_s = *limit;
  }
}

// ---- the document --------------------------------------------------------------------------

// The core's own checks, the last line: what they refuse, the checks above missed.
template <typename F>
void CoreCheck(const std::string& path, F&& check) {
  try {
    check();
  } catch (const std::invalid_argument& e) {
    Fail("invalid_value", path, (path.empty() ? std::string("task") : path) + ": " + e.what());
  }
}

Task ParseDocument(const json& document) {
  const ObjectReader top(
      document, "", {"name", "robot", "actuator", "index", "trajectory", "output", "integration"});
  Task task;
  task.robot = ParseRobot(top.Require("robot"), &task.warnings);
  const int dof = task.robot.dof();
  task.actuation = ParseActuator(top.Require("actuator"), dof);
  const int index = ReadChoice(top.Require("index"), "/index", {"J1", "J2", "JT"});
  task.index = index == 0 ? CostIndex::kJ1 : index == 1 ? CostIndex::kJ2 : CostIndex::kJT;
  if (task.index == CostIndex::kJT) {
    for (int j = 0; j < dof; ++j) {
      if (!task.actuation.joints[j].motor) {
        const std::string p = "/actuator/joints/" + std::to_string(j) + "/motor";
        Fail("missing_field", p,
             p +
                 ": index \"JT\" (energy drawn from the supply) needs motor data on every joint "
                 "(resistance, torque_constant, gear_ratio, recovery); " +
                 JointLabel(task.robot, j) + " has none");
      }
    }
  }
  ParseTrajectory(top.Require("trajectory"), task.robot, &task);
  if (const json* output = top.Find("output")) ParseOutput(*output, &task);
  task.stiffness_options.time_limit_s = kDefaultIntegrationTimeLimit;
  if (const json* integration = top.Find("integration")) ParseIntegration(*integration, &task);
  if (const json* name = top.Find("name")) {
    task.name = detail::ReadString(*name, "/name");
    const std::size_t length = detail::CodePoints(task.name);
    if (length > static_cast<std::size_t>(kMaxNameLength)) {
      Fail("too_large", "/name",
           "/name: expected at most " + std::to_string(kMaxNameLength) + " characters, got " +
               std::to_string(length));
    }
    // A NUL was kept in the result but cut in the job list (SQLite's text functions stop at
    // it, PostgreSQL's jsonb refuses it): a name is free text for people, without controls.
    for (std::size_t i = 0; i < task.name.size(); ++i) {
      const auto c = static_cast<unsigned char>(task.name[i]);
      if (c < 0x20 || c == 0x7f) {
        Fail("invalid_value", "/name",
             "/name: expected free text without control characters (U+0000..U+001F, U+007F), "
             "got one at byte " +
                 std::to_string(i));
      }
    }
  }

  CoreCheck("/robot", [&] { task.robot.Validate(); });
  CoreCheck("/actuator", [&] { task.actuation.Validate(dof); });
  if (task.kind != Task::Kind::kOptimize) {
    CoreCheck("/trajectory", [&] {
      task.trajectory.Validate();
      if (task.trajectory.dof() != dof) {
        throw std::invalid_argument("expected a trajectory of " + std::to_string(dof) +
                                    " joints, got " + std::to_string(task.trajectory.dof()));
      }
    });
  }
  const std::string options = task.stiffness_options.Validate();
  if (!options.empty()) Fail("invalid_value", "/integration", "/integration: " + options);
  for (std::string& warning : detail::TaskWarnings(task))
    task.warnings.push_back(std::move(warning));
  return task;
}

}  // namespace

ParsedTask ParseTaskJson(const json& document) {
  ParsedTask parsed;
  try {
    parsed.task = ParseDocument(document);
  } catch (const detail::Failure& failure) {
    parsed.error = failure.error;
  } catch (const std::bad_alloc&) {
    parsed.error = Error{"too_large", "the task does not fit in memory", ""};
  } catch (const std::exception& e) {
    parsed.error =
        Error{"invalid_value", std::string("the task could not be read: ") + e.what(), ""};
  } catch (...) {
    parsed.error = Error{"invalid_value", "the task could not be read", ""};
  }
  return parsed;
}

ParsedTask ParseTask(std::string_view text) {
  json document;
  if (auto error = detail::ParseJsonText(text, &document)) {
    ParsedTask parsed;
    parsed.error = std::move(error);
    return parsed;
  }
  return ParseTaskJson(document);
}

const char* ToString(Task::Kind kind) {
  switch (kind) {
    case Task::Kind::kFourier:
      return "fourier";
    case Task::Kind::kSamples:
      return "samples";
    case Task::Kind::kOptimize:
      return "optimize";
  }
  return "?";
}

}  // namespace springtune::proto
