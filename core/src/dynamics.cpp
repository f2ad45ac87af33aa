// Non-template parts of dynamics.hpp: the planar arm's forward and inverse kinematics.
#include "springtune/core/dynamics.hpp"

#include <cmath>

namespace springtune {

std::array<double, 2> ForwardKinematics(const ArmModel& model, const double* q) {
  double phi = 0.0;
  std::array<double, 2> p{0.0, 0.0};
  for (int j = 0; j < model.dof(); ++j) {
    phi += q[j];
    p[0] += model.links[j].length * std::cos(phi);
    p[1] += model.links[j].length * std::sin(phi);
  }
  return p;
}

bool InverseKinematics2(const ArmModel& model, const std::array<double, 2>& point, Elbow elbow,
                        std::array<double, 2>* q) {
  if (model.dof() != 2) return false;
  const double l1 = model.links[0].length;
  const double l2 = model.links[1].length;
  const double x = point[0];
  const double y = point[1];
  const double r2 = x * x + y * y;
  double c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  constexpr double kSlack = 1e-12;  // points on the workspace boundary, up to rounding
  if (!std::isfinite(c2) || c2 > 1.0 + kSlack || c2 < -1.0 - kSlack) return false;
  c2 = std::fmax(-1.0, std::fmin(1.0, c2));
  const double s2 = std::sqrt(1.0 - c2 * c2);
  // Candidate with q2 < 0 puts the elbow counter-clockwise of the base→point ray.
  std::array<double, 2> candidate[2];
  for (int k = 0; k < 2; ++k) {
    const double q2 = std::atan2(k == 0 ? -s2 : s2, c2);
    const double q1 = std::atan2(y, x) - std::atan2(l2 * std::sin(q2), l1 + l2 * std::cos(q2));
    candidate[k] = {q1, q2};
  }
  // "up": the elbow on the +y side of the line through base and point. The elbow of the q2 < 0
  // candidate is counter-clockwise of the ray, which is the +y side when the point has x > 0.
  const bool ccw_is_up = x >= 0.0;
  const int up = ccw_is_up ? 0 : 1;
  *q = candidate[elbow == Elbow::kUp ? up : 1 - up];
  return true;
}

}  // namespace springtune
