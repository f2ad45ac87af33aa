// The "robot" block of a task in URDF (urdf_robot.hpp). Three passes over the document:
//  1. the raw XML (tinyxml, which urdfdom itself uses): well-formedness, xacro, and what urdfdom
//     lets pass or only logs (an <inertial> without <mass>/<inertia>, which it keeps as a
//     massless or inertia-free link), plus clearer messages for unknown joint types and
//     revolute joints without <limit effort velocity>;
//  2. urdfdom's parseURDF, with its console_bridge log captured: any error it logs refuses the
//     document with its reason, even when it still returns a model;
//  3. the parsed model: numbers urdfdom accepts but physics does not (negative mass or damping,
//     a zero axis, an inertia that is not PSD or violates the triangle inequality), then the
//     chain root → tip into RobotModel bodies, with every link off the path merged, at its
//     q = 0 placement, into the path body it hangs from.
#include "urdf_robot.hpp"

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include "json_reader.hpp"
#include "physical_bounds.hpp"

namespace springtune::proto::detail {
namespace {

using nlohmann::json;

const char* const kUrdfPath = "/robot/urdf";

// A name from the document for a message: sanitised and clipped.
std::string Quote(const std::string& name) {
  std::string clipped = SanitizeUtf8(name);
  if (CodePoints(clipped) > 80) {
    std::size_t cut = 80;
    while (cut < clipped.size() && (static_cast<unsigned char>(clipped[cut]) & 0xC0) == 0x80) {
      ++cut;
    }
    clipped = clipped.substr(0, cut) + "…";
  }
  return "\"" + clipped + "\"";
}

[[noreturn]] void FailUrdf(const std::string& message) {
  Fail("invalid_value", kUrdfPath, std::string(kUrdfPath) + ": " + message);
}

// ---- pass 1: the raw XML ------------------------------------------------------------------

bool StartsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

void RefuseXacro(const TiXmlElement* e) {
  for (; e != nullptr; e = e->NextSiblingElement()) {
    const std::string& value = e->ValueStr();
    if (StartsWith(value, "xacro:")) {
      FailUrdf("xacro is not supported (found <" + SanitizeUtf8(value) +
               ">); expand the file first (xacro robot.urdf.xacro > robot.urdf) and send "
               "the resulting URDF");
    }
    for (const TiXmlAttribute* a = e->FirstAttribute(); a != nullptr; a = a->Next()) {
      if (std::string(a->Name()) == "xmlns:xacro") {
        FailUrdf(
            "xacro is not supported (the document declares the xmlns:xacro namespace); "
            "expand the file first (xacro robot.urdf.xacro > robot.urdf) and send the "
            "resulting URDF");
      }
    }
    RefuseXacro(e->FirstChildElement());
  }
}

std::string NameOf(const TiXmlElement* e) {
  const char* name = e->Attribute("name");
  return name == nullptr ? std::string("(unnamed)") : std::string(name);
}

void CheckRawLink(const TiXmlElement* link) {
  const std::string label = "link " + Quote(NameOf(link));
  for (const TiXmlElement* in = link->FirstChildElement("inertial"); in != nullptr;
       in = in->NextSiblingElement("inertial")) {
    const TiXmlElement* mass = in->FirstChildElement("mass");
    if (mass == nullptr) FailUrdf(label + ": inertial has no <mass>");
    if (mass->Attribute("value") == nullptr) {
      FailUrdf(label + ": inertial <mass> has no value attribute");
    }
    const TiXmlElement* inertia = in->FirstChildElement("inertia");
    if (inertia == nullptr) {
      FailUrdf(label + ": inertial has no <inertia ixx ixy ixz iyy iyz izz>");
    }
    for (const char* member : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) {
      if (inertia->Attribute(member) == nullptr) {
        FailUrdf(label + ": inertial <inertia> has no " + member + " attribute");
      }
    }
  }
}

void CheckRawJoint(const TiXmlElement* joint, const std::set<std::string>& links) {
  const std::string label = "joint " + Quote(NameOf(joint));
  for (const char* end : {"parent", "child"}) {
    const TiXmlElement* e = joint->FirstChildElement(end);
    const char* link = e == nullptr ? nullptr : e->Attribute("link");
    if (link == nullptr) FailUrdf(label + ": has no <" + end + " link=...>");
    if (links.count(link) == 0) {
      FailUrdf(label + ": its " + end + " link " + Quote(link) + " is not a <link> of the URDF");
    }
  }
  const char* type = joint->Attribute("type");
  if (type == nullptr) FailUrdf(label + ": has no type attribute");
  const std::string t = type;
  if (t != "revolute" && t != "continuous" && t != "prismatic" && t != "fixed" && t != "floating" &&
      t != "planar") {
    FailUrdf(label + ": unknown joint type " + Quote(t) +
             " (URDF knows revolute, continuous, prismatic, fixed, floating and planar)");
  }
  if (t == "revolute" || t == "prismatic") {
    const TiXmlElement* limit = joint->FirstChildElement("limit");
    if (limit == nullptr || limit->Attribute("effort") == nullptr ||
        limit->Attribute("velocity") == nullptr) {
      FailUrdf(label + ": a " + t + " joint needs <limit effort=... velocity=...> (URDF " +
               "requires it; lower and upper are optional)");
    }
  }
}

// tinyxml parses recursively: refuse a deeply nested document before it does. A lexical scan
// (comments, CDATA, declarations and quoted attribute values skipped) that may only
// overestimate the depth of ill-formed text, which tinyxml then refuses anyway.
constexpr int kMaxXmlDepth = 100;

void CheckNesting(const std::string& text) {
  int depth = 0;
  std::size_t i = 0;
  auto skip_past = [&](const char* end) {
    const std::size_t at = text.find(end, i);
    i = at == std::string::npos ? text.size() : at + std::char_traits<char>::length(end);
  };
  while ((i = text.find('<', i)) != std::string::npos) {
    if (text.compare(i, 4, "<!--") == 0) {
      skip_past("-->");
    } else if (text.compare(i, 9, "<![CDATA[") == 0) {
      skip_past("]]>");
    } else if (text.compare(i, 2, "<?") == 0) {
      skip_past("?>");
    } else if (text.compare(i, 2, "<!") == 0) {
      skip_past(">");
    } else if (text.compare(i, 2, "</") == 0) {
      --depth;
      skip_past(">");
    } else {
      // A start tag: to its '>', outside quoted values; "/>" closes it at once.
      char quote = 0;
      std::size_t k = i + 1;
      for (; k < text.size(); ++k) {
        const char c = text[k];
        if (quote != 0) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (k >= text.size() || text[k - 1] != '/') ++depth;
      if (depth > kMaxXmlDepth) {
        FailUrdf("elements nest deeper than " + std::to_string(kMaxXmlDepth) + " levels");
      }
      i = k;
    }
  }
}

void CheckRawDocument(const std::string& text) {
  CheckNesting(text);
  TiXmlDocument doc;
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error()) {
    const std::string where = doc.ErrorRow() > 0 ? " at line " + std::to_string(doc.ErrorRow()) +
                                                       ", column " + std::to_string(doc.ErrorCol())
                                                 : std::string();
    FailUrdf("malformed XML" + where + ": " + SanitizeUtf8(doc.ErrorDesc()));
  }
  const TiXmlElement* robot = doc.RootElement();
  if (robot == nullptr) FailUrdf("expected a <robot> element, got no element");
  RefuseXacro(robot);
  if (robot->ValueStr() != "robot") {
    FailUrdf("expected the document element <robot>, got <" + SanitizeUtf8(robot->ValueStr()) +
             ">");
  }
  std::set<std::string> links;
  for (const TiXmlElement* e = robot->FirstChildElement("link"); e != nullptr;
       e = e->NextSiblingElement("link")) {
    CheckRawLink(e);
    if (const char* name = e->Attribute("name")) links.insert(name);
  }
  for (const TiXmlElement* e = robot->FirstChildElement("joint"); e != nullptr;
       e = e->NextSiblingElement("joint")) {
    CheckRawJoint(e, links);
  }
}

// ---- pass 2: urdfdom, with its log captured --------------------------------------------------

class LogCapture : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(text);
  }
  std::vector<std::string> errors;
};

std::mutex& ConsoleMutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& text) {
  LogCapture capture;
  urdf::ModelInterfaceSharedPtr model;
  {
    const std::lock_guard<std::mutex> lock(ConsoleMutex());
    console_bridge::useOutputHandler(&capture);
    struct Restore {
      ~Restore() { console_bridge::restorePreviousOutputHandler(); }
    } restore;
    try {
      model = urdf::parseURDF(text);
    } catch (const std::exception& e) {
      capture.errors.push_back(e.what());
      model.reset();
    }
  }
  if (model == nullptr || !capture.errors.empty()) {
    std::string reason;
    for (const std::string& e : capture.errors) {
      if (!reason.empty()) reason += "; ";
      reason += e;
      if (reason.size() > 600) break;
    }
    if (reason.empty()) reason = "no reason given";
    FailUrdf("urdfdom refused the URDF: " + SanitizeUtf8(reason));
  }
  return model;
}

// ---- pass 3: the model ----------------------------------------------------------------------

struct Frame {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Frame operator*(const Frame& b) const { return {R * b.R, p + R * b.p}; }
};

Frame FromPose(const urdf::Pose& pose) {
  Frame f;
  const urdf::Rotation& r = pose.rotation;
  f.R = Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
  f.p = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return f;
}

std::string Num(double v) { return FormatNumber(v); }

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

// The inertia tensor about the COM in the inertial frame, as written.
Eigen::Matrix3d InertiaOf(const urdf::Inertial& in) {
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  return I;
}

void CheckLinks(const urdf::ModelInterface& model) {
  for (const auto& [name, link] : model.links_) {
    if (!link->inertial) continue;
    const std::string label = "link " + Quote(name) + ": inertial ";
    const urdf::Inertial& in = *link->inertial;
    if (!std::isfinite(in.mass) || in.mass < 0.0) {
      FailUrdf(label + "mass must be >= 0 kg, got " + Num(in.mass));
    }
    if (in.mass > kMaxMass) {
      FailUrdf(label + "mass must be at most " + Num(kMaxMass) +
               " kg (the physical bounds of proto/README.md), got " + Num(in.mass));
    }
    const Eigen::Matrix3d I = InertiaOf(in);
    if (!I.allFinite()) FailUrdf(label + "inertia must be finite");
    if (I.cwiseAbs().maxCoeff() > kMaxInertia) {
      FailUrdf(label + "inertia entries must be at most " + Num(kMaxInertia) +
               " kg·m² in magnitude (the physical bounds of proto/README.md)");
    }
    const Frame com = FromPose(in.origin);
    if (!com.p.allFinite() || com.p.cwiseAbs().maxCoeff() > kMaxLength) {
      FailUrdf(label + "origin must be within " + Num(kMaxLength) +
               " m of its link (the physical bounds of proto/README.md)");
    }
    Eigen::Vector3d lambda =
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I, Eigen::EigenvaluesOnly).eigenvalues();
    const double scale = std::max(std::fabs(I.trace()), I.cwiseAbs().maxCoeff());
    const double tol = 1e-9 * scale;
    if (lambda.minCoeff() < -tol) {
      FailUrdf(label + "inertia must be positive semidefinite, its principal moments are " +
               Num(lambda(0)) + ", " + Num(lambda(1)) + ", " + Num(lambda(2)) + " kg·m²");
    }
    // Ascending: the largest must not exceed the sum of the other two.
    if (lambda(2) > lambda(0) + lambda(1) + tol) {
      FailUrdf(label + "inertia violates the triangle inequality (no rigid body has it): its " +
               "principal moments are " + Num(lambda(0)) + ", " + Num(lambda(1)) + ", " +
               Num(lambda(2)) + " kg·m², and the largest exceeds the sum of the other two");
    }
  }
}

void CheckJoints(const urdf::ModelInterface& model) {
  for (const auto& [name, joint] : model.joints_) {
    const std::string label = "joint " + Quote(name) + ": ";
    const urdf::Joint& j = *joint;
    if (j.type != urdf::Joint::FIXED && j.type != urdf::Joint::FLOATING) {
      const Eigen::Vector3d a(j.axis.x, j.axis.y, j.axis.z);
      if (!a.allFinite()) FailUrdf(label + "axis must be finite");
      if (a.norm() < 1e-12) FailUrdf(label + "axis must not be zero");
    }
    const Frame origin = FromPose(j.parent_to_joint_origin_transform);
    if (!origin.R.allFinite() || !origin.p.allFinite()) {
      FailUrdf(label + "origin must be finite");
    }
    if (origin.p.cwiseAbs().maxCoeff() > kMaxLength) {
      FailUrdf(label + "origin must be within " + Num(kMaxLength) +
               " m of its parent (the physical bounds of proto/README.md)");
    }
    if (j.dynamics) {
      if (!std::isfinite(j.dynamics->damping) || j.dynamics->damping < 0.0) {
        FailUrdf(label + "dynamics damping must be >= 0 N·m·s/rad, got " +
                 Num(j.dynamics->damping));
      }
      if (j.dynamics->damping > kMaxDamping) {
        FailUrdf(label + "dynamics damping must be at most " + Num(kMaxDamping) +
                 " N·m·s/rad (the physical bounds of proto/README.md), got " +
                 Num(j.dynamics->damping));
      }
    }
    if (j.limits && (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::PRISMATIC)) {
      const double lo = j.limits->lower, hi = j.limits->upper;
      if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
        FailUrdf(label + "limit lower must not exceed upper, got lower " + Num(lo) + " and upper " +
                 Num(hi));
      }
    }
  }
}

int EditDistance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t k = 0; k <= b.size(); ++k) row[k] = static_cast<int>(k);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = static_cast<int>(i);
    for (std::size_t k = 1; k <= b.size(); ++k) {
      const int up = row[k];
      row[k] = std::min({row[k] + 1, row[k - 1] + 1, diag + (a[i - 1] == b[k - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// `"a", "b", "c"`: the links closest to `name`, at most five.
std::string Candidates(const urdf::ModelInterface& model, const std::string& name) {
  std::vector<std::pair<int, std::string>> ranked;
  for (const auto& entry : model.links_) {
    ranked.emplace_back(EditDistance(name, entry.first), entry.first);
  }
  std::sort(ranked.begin(), ranked.end());
  std::string out;
  for (std::size_t i = 0; i < ranked.size() && i < 5; ++i) {
    if (!out.empty()) out += ", ";
    out += Quote(ranked[i].second);
  }
  if (ranked.size() > 5) out += ", …";
  return out;
}

urdf::LinkConstSharedPtr FindLink(const urdf::ModelInterface& model, const json& value,
                                  const std::string& path) {
  const std::string name = ReadString(value, path);
  urdf::LinkConstSharedPtr link = model.getLink(name);
  if (link == nullptr) {
    Fail("invalid_value", path,
         path + ": expected the name of a link of the URDF (closest: " + Candidates(model, name) +
             "), got " + Quote(name));
  }
  return link;
}

Eigen::Vector3d ReadGravity(const json* value, const std::string& path) {
  if (value == nullptr) return Eigen::Vector3d(0.0, 0.0, -9.81);
  const json& g = ReadArray(*value, path);
  Expect(g.size() == 3, path, "a gravity vector [gx, gy, gz] of 3 numbers (m/s², root frame)",
         Describe(g));
  Eigen::Vector3d out;
  for (int c = 0; c < 3; ++c) out(c) = ReadNumber(g[c], Child(path, c), "m/s²");
  return out;
}

// The mass properties of a body being merged: Σ m, Σ m c, and the inertias about the origin.
struct MassSum {
  double mass = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();        // Σ m c
  Eigen::Matrix3d about_com = Eigen::Matrix3d::Zero();    // Σ I_c (body axes)
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();       // Σ m c cᵀ
  std::vector<std::pair<double, Eigen::Vector3d>> parts;  // (m, c), for the parallel axes

  void Add(const urdf::Inertial& in, const Frame& link_in_body) {
    const Frame com = link_in_body * FromPose(in.origin);
    mass += in.mass;
    first += in.mass * com.p;
    about_com += com.R * InertiaOf(in) * com.R.transpose();
    parts.emplace_back(in.mass, com.p);
  }

  void Into(RobotBody* b) const {
    b->mass = mass;
    b->com = mass > 0.0 ? Eigen::Vector3d(first / mass) : Eigen::Vector3d::Zero();
    Eigen::Matrix3d I = about_com;
    for (const auto& [m, c] : parts) {
      const Eigen::Vector3d d = c - b->com;
      I += m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    b->inertia = 0.5 * (I + I.transpose());
  }
};

RobotModel BuildModel(const urdf::ModelInterface& model, const json* root_value,
                      const json* tip_value, const Eigen::Vector3d& gravity,
                      std::vector<std::string>* notes) {
  urdf::LinkConstSharedPtr root =
      root_value != nullptr ? FindLink(model, *root_value, "/robot/root") : model.getRoot();
  if (root == nullptr) FailUrdf("the URDF has no root link");

  // The tip: given, or the leaf that ends the single chain below root.
  urdf::LinkConstSharedPtr tip;
  if (tip_value != nullptr) {
    tip = FindLink(model, *tip_value, "/robot/tip");
  } else {
    tip = root;
    while (!tip->child_links.empty()) {
      if (tip->child_links.size() > 1) {
        std::string children;
        for (const auto& c : tip->child_links) {
          if (!children.empty()) children += ", ";
          children += Quote(c->name);
        }
        Fail("missing_field", "/robot/tip",
             "/robot/tip: the URDF's tree below " + Quote(root->name) + " branches at link " +
                 Quote(tip->name) + " (children " + children +
                 "); name the end-effector link as \"tip\"");
      }
      tip = tip->child_links.front();
    }
  }

  // The path root → tip, joint by joint.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip; l != root;) {
    if (l->parent_joint == nullptr) {
      Fail("invalid_value", "/robot/tip",
           "/robot/tip: link " + Quote(tip->name) + " is not below the root link " +
               Quote(root->name));
    }
    path.push_back(l->parent_joint);
    l = model.getLink(l->parent_joint->parent_link_name);
    if (l == nullptr) FailUrdf("joint " + Quote(path.back()->name) + " has no parent link");
  }
  std::reverse(path.begin(), path.end());

  std::map<std::string, int> actuated;  // joint name → body index
  for (const auto& j : path) {
    if (j->type == urdf::Joint::PRISMATIC || j->type == urdf::Joint::FLOATING ||
        j->type == urdf::Joint::PLANAR) {
      FailUrdf("joint " + Quote(j->name) + " on the chain " + Quote(root->name) + " → " +
               Quote(tip->name) + " is " + TypeName(j->type) +
               "; only revolute and continuous joints can be actuated (and fixed ones merged)");
    }
    if (j->mimic) {
      FailUrdf("joint " + Quote(j->name) + " on the chain mimics joint " +
               Quote(j->mimic->joint_name) + "; mimic joints are not supported on the chain");
    }
    if (j->type == urdf::Joint::FIXED) continue;
    const int index = static_cast<int>(actuated.size());
    actuated[j->name] = index;
  }
  const int n = static_cast<int>(actuated.size());
  if (n == 0) {
    const std::string what = "the chain " + Quote(root->name) + " → " + Quote(tip->name) +
                             " has no revolute or continuous joint: nothing to actuate";
    if (tip_value != nullptr) Fail("invalid_value", "/robot/tip", "/robot/tip: " + what);
    FailUrdf(what);
  }
  if (n > kMaxUrdfJoints) {
    Fail("too_large", kUrdfPath,
         std::string(kUrdfPath) + ": expected at most " + std::to_string(kMaxUrdfJoints) +
             " actuated joints on the chain " + Quote(root->name) + " → " + Quote(tip->name) +
             ", got " + std::to_string(n));
  }

  RobotModel robot;
  robot.bodies.resize(n);
  robot.gravity = gravity;
  std::vector<MassSum> masses(n);

  // Every link below root: its owner (the last actuated path joint above it, −1 for none) and
  // its frame in the owner's body frame (the root frame for −1), movable joints off the path at
  // q = 0.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int owner;
    Frame frame;
  };
  std::vector<Item> stack{{root, -1, Frame{}}};
  bool tip_seen = false;
  while (!stack.empty()) {
    const Item item = stack.back();
    stack.pop_back();
    if (item.owner >= 0 && item.link->inertial) {
      masses[item.owner].Add(*item.link->inertial, item.frame);
    }
    if (item.link == tip) {
      tip_seen = true;
      robot.tip_rotation = item.frame.R;
      robot.tip_translation = item.frame.p;
    }
    for (const auto& j : item.link->child_joints) {
      urdf::LinkConstSharedPtr child = model.getLink(j->child_link_name);
      if (child == nullptr) continue;  // urdfdom's tree has them all
      const Frame origin = item.frame * FromPose(j->parent_to_joint_origin_transform);
      const auto a = actuated.find(j->name);
      if (a != actuated.end()) {
        RobotBody& b = robot.bodies[a->second];
        b.joint_name = j->name;
        b.rotation = origin.R;
        b.translation = origin.p;
        b.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
        b.damping = j->dynamics ? j->dynamics->damping : 0.0;
        if (notes != nullptr && j->dynamics && j->dynamics->friction != 0.0) {
          notes->push_back("joint " + Quote(j->name) + ": its dynamics friction (" +
                           Num(j->dynamics->friction) +
                           " N·m) is ignored; springtune models viscous damping only");
        }
        if (j->type == urdf::Joint::REVOLUTE && j->limits && j->limits->lower != j->limits->upper) {
          b.lower = j->limits->lower;
          b.upper = j->limits->upper;
        }
        stack.push_back({child, a->second, Frame{}});
      } else {
        stack.push_back({child, item.owner, origin});
      }
    }
  }
  if (!tip_seen) FailUrdf("link " + Quote(tip->name) + " is not reachable from the root");
  for (int k = 0; k < n; ++k) masses[k].Into(&robot.bodies[k]);
  return robot;
}

}  // namespace

bool IsUrdfRobot(const nlohmann::json& robot) {
  return robot.is_object() && (robot.contains("urdf") || robot.contains("urdf_file"));
}

RobotModel ReadUrdfRobot(const nlohmann::json& robot, std::vector<std::string>* notes) {
  const ObjectReader r(robot, "/robot", {"urdf", "urdf_file", "root", "tip", "gravity"});
  if (r.Find("urdf_file") != nullptr) {
    const std::string p = r.PathOf("urdf_file");
    Fail("invalid_value", p,
         p + ": a URDF file is read by the client, not here: springtune solve/submit inline "
             "it; send the URDF text as \"urdf\"");
  }
  const std::string path = kUrdfPath;
  const std::string text = ReadString(r.Require("urdf"), path);
  if (text.size() > kMaxUrdfBytes) {
    Fail("too_large", path,
         path + ": expected a URDF of at most " + std::to_string(kMaxUrdfBytes) + " bytes, got " +
             std::to_string(text.size()));
  }
  if (text.find('\0') != std::string::npos) FailUrdf("the URDF text contains a NUL character");
  // Gravity first: it does not depend on the document, and its error is cheaper to report.
  const Eigen::Vector3d gravity = ReadGravity(r.Find("gravity"), r.PathOf("gravity"));

  CheckRawDocument(text);
  const urdf::ModelInterfaceSharedPtr model = ParseWithUrdfdom(text);
  CheckLinks(*model);
  CheckJoints(*model);
  return BuildModel(*model, r.Find("root"), r.Find("tip"), gravity, notes);
}

}  // namespace springtune::proto::detail
