// The motor reference as smooth periodic functions (arm_reference.hpp).
#include "springtune/drivers/arm_reference.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "springtune/core/kinematics.hpp"

namespace springtune::drivers {
namespace {

// Harmonics above the last one that stands out of the transform's rounding floor (about
// N·ε of the largest coefficient): a sinusoidal q gives a θ and a τ whose harmonics fall off
// geometrically, so of the 127 of a 256-sample series only a dozen or so carry anything.
FourierTrajectory Trimmed(FourierTrajectory series) {
  double largest = series.offset.cwiseAbs().maxCoeff();
  const int H = series.harmonics();
  for (int k = 0; k < H; ++k) {
    largest = std::max(largest, series.cos_coeff.col(k).cwiseAbs().maxCoeff() +
                                    series.sin_coeff.col(k).cwiseAbs().maxCoeff());
  }
  int keep = H;
  while (keep > 0 && series.cos_coeff.col(keep - 1).cwiseAbs().maxCoeff() +
                             series.sin_coeff.col(keep - 1).cwiseAbs().maxCoeff() <=
                         1e-13 * largest) {
    --keep;
  }
  series.cos_coeff.conservativeResize(Eigen::NoChange, keep);
  series.sin_coeff.conservativeResize(Eigen::NoChange, keep);
  return series;
}

// Adds Σ_k (a_k cos kΩt + b_k sin kΩt) and its time derivative for joint-major coefficients,
// given cos kΩt and sin kΩt in c[k−1], s[k−1].
void AddSeries(const FourierTrajectory& series, const std::vector<double>& c,
               const std::vector<double>& s, double omega, Eigen::VectorXd* value,
               Eigen::VectorXd* rate) {
  *value = series.offset;
  if (rate) rate->setZero(series.dof());
  for (int k = 1; k <= series.harmonics(); ++k) {
    const double ck = c[k - 1];
    const double sk = s[k - 1];
    for (int j = 0; j < series.dof(); ++j) {
      const double a = series.cos_coeff(j, k - 1);
      const double b = series.sin_coeff(j, k - 1);
      (*value)(j) += a * ck + b * sk;
      if (rate) (*rate)(j) += k * omega * (b * ck - a * sk);
    }
  }
}

}  // namespace

void ArmReference::Validate() const {
  if (!(std::isfinite(period) && period > 0.0)) {
    throw std::invalid_argument("reference: period must be positive and finite, got " +
                                std::to_string(period));
  }
  q.Validate();
  theta.Validate();
  tau.Validate();
  if (theta.dof() != q.dof() || tau.dof() != q.dof()) {
    throw std::invalid_argument("reference: expected q, theta and tau for the same joints, got " +
                                std::to_string(q.dof()) + ", " + std::to_string(theta.dof()) +
                                ", " + std::to_string(tau.dof()));
  }
  for (const FourierTrajectory* s : {&q, &theta, &tau}) {
    if (std::fabs(s->period - period) > 1e-12 * period) {
      throw std::invalid_argument("reference: every series must have the period " +
                                  std::to_string(period) + " s, got " + std::to_string(s->period));
    }
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    const CartesianWaypoint& w = waypoints[i];
    const std::string where = "reference: waypoints[" + std::to_string(i) + "]";
    if (!(w.time >= 0.0 && w.time < period)) {
      throw std::invalid_argument(where + ".time: expected 0 <= time < " + std::to_string(period) +
                                  " s, got " + std::to_string(w.time));
    }
    if (!w.point.allFinite()) {
      throw std::invalid_argument(where + ".point: must be finite");
    }
  }
}

ArmReference ReferenceFromSamples(double period, const Eigen::MatrixXd& q,
                                  const Eigen::MatrixXd& theta, const Eigen::MatrixXd& tau) {
  if (theta.rows() != q.rows() || tau.rows() != q.rows() || theta.cols() != q.cols() ||
      tau.cols() != q.cols()) {
    throw std::invalid_argument(
        "ReferenceFromSamples: expected q, theta and tau of the same shape (joints × N), got " +
        std::to_string(q.rows()) + "×" + std::to_string(q.cols()) + ", " +
        std::to_string(theta.rows()) + "×" + std::to_string(theta.cols()) + ", " +
        std::to_string(tau.rows()) + "×" + std::to_string(tau.cols()));
  }
  if (!q.allFinite() || !theta.allFinite() || !tau.allFinite()) {
    throw std::invalid_argument("ReferenceFromSamples: samples must be finite");
  }
  ArmReference ref;
  ref.period = period;
  ref.q = Trimmed(FourierFromSamples(period, q, -1));
  ref.theta = Trimmed(FourierFromSamples(period, theta, -1));
  ref.tau = Trimmed(FourierFromSamples(period, tau, -1));
  return ref;
}

ArmReference ReferenceFromSolution(const TrajectorySamples& samples) {
  return ReferenceFromSamples(samples.period, samples.q, samples.theta, samples.tau);
}

ArmReference PlanReference(const RobotModel& arm, const Actuation& actuation,
                           const FourierTrajectory& trajectory,
                           const std::vector<SpringSetting>& springs, int samples) {
  if (samples < 3) {
    throw std::invalid_argument("PlanReference: expected at least 3 samples, got " +
                                std::to_string(samples));
  }
  return ReferenceFromSolution(SampleSolution(arm, actuation, trajectory, springs, samples));
}

CartesianWaypoint WaypointFromJoints(const RobotModel& arm, double time, const Eigen::VectorXd& q) {
  if (q.size() != arm.dof()) {
    throw std::invalid_argument("WaypointFromJoints: expected " + std::to_string(arm.dof()) +
                                " joint angles, got " + std::to_string(q.size()));
  }
  CartesianWaypoint w;
  w.time = time;
  w.point = TipPosition(arm, q);
  return w;
}

void EvaluateReference(const ArmReference& reference, double t, ReferencePoint* point) {
  const int H =
      std::max({reference.q.harmonics(), reference.theta.harmonics(), reference.tau.harmonics()});
  std::vector<double>& c = point->cos_kt;
  std::vector<double>& s = point->sin_kt;
  c.resize(std::max(H, 1));
  s.resize(std::max(H, 1));
  const double omega = 6.283185307179586476925286766559 / reference.period;
  // Reduce t to one period first: the recurrence is then seeded with an accurate angle.
  const double phase = std::fmod(t, reference.period);
  c[0] = std::cos(omega * phase);
  s[0] = std::sin(omega * phase);
  for (int k = 1; k < H; ++k) {
    c[k] = c[k - 1] * c[0] - s[k - 1] * s[0];
    s[k] = s[k - 1] * c[0] + c[k - 1] * s[0];
  }
  AddSeries(reference.q, c, s, omega, &point->q, &point->dq);
  AddSeries(reference.theta, c, s, omega, &point->theta, &point->dtheta);
  AddSeries(reference.tau, c, s, omega, &point->tau, nullptr);
}

}  // namespace springtune::drivers
