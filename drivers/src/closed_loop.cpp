// The simulated arm's closed loop, its RK4 step and its automatic step size (closed_loop.hpp).
#include "closed_loop.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace springtune::drivers {
namespace {

constexpr int kMaxAutomaticSteps = 10000000;
constexpr int kStepProbes = 8;  // points of the reference where the automatic step looks

// The reference's own bandwidth: kΩ of its highest harmonic that still matters (1e-6 of the
// largest), the fastest the controller is forced, which the Jacobian does not see.
double ReferenceBandwidth(const ArmReference& reference) {
  double largest = 0.0;
  int highest = 0;
  for (const FourierTrajectory* s : {&reference.theta, &reference.tau}) {
    for (int k = 0; k < s->harmonics(); ++k) {
      largest = std::max(largest, s->cos_coeff.col(k).cwiseAbs().maxCoeff() +
                                      s->sin_coeff.col(k).cwiseAbs().maxCoeff());
    }
  }
  for (const FourierTrajectory* s : {&reference.theta, &reference.tau}) {
    for (int k = 0; k < s->harmonics(); ++k) {
      if (s->cos_coeff.col(k).cwiseAbs().maxCoeff() + s->sin_coeff.col(k).cwiseAbs().maxCoeff() >=
          1e-6 * largest) {
        highest = std::max(highest, k + 1);
      }
    }
  }
  return highest * 6.283185307179586476925286766559 / reference.period;
}

}  // namespace

ClosedLoop::ClosedLoop(const ArmPlant& plant, const ArmReference& reference,
                       const ControllerGains& gains)
    : plant_(plant),
      reference_(reference),
      gains_(gains),
      data_(plant),
      noise_q_(Eigen::VectorXd::Zero(plant.dof())),
      noise_dq_(Eigen::VectorXd::Zero(plant.dof())),
      noise_theta_(Eigen::VectorXd::Zero(plant.dof())),
      noise_dtheta_(Eigen::VectorXd::Zero(plant.dof())),
      theta_(plant.dof()),
      dtheta_(plant.dof()),
      tau_(plant.dof()) {
  const int size = plant.state_size();
  for (Eigen::VectorXd* v : {&k2_, &k3_, &k4_, &stage_}) v->resize(size);
}

bool ClosedLoop::Derivative(double t, const Eigen::VectorXd& x, Eigen::VectorXd* dx) {
  EvaluateReference(reference_, t, &point_);
  Measure(x, &theta_, &dtheta_);
  MotorTorque(gains_, point_, theta_, dtheta_, &tau_);
  return PlantDerivative(plant_, data_, x, tau_, dx);
}

bool ClosedLoop::Step(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& k1, double h,
                      Eigen::VectorXd* out) {
  stage_ = x + 0.5 * h * k1;
  if (!Derivative(t + 0.5 * h, stage_, &k2_)) return false;
  stage_ = x + 0.5 * h * k2_;
  if (!Derivative(t + 0.5 * h, stage_, &k3_)) return false;
  stage_ = x + h * k3_;
  if (!Derivative(t + h, stage_, &k4_)) return false;
  *out = x + (h / 6.0) * (k1 + 2.0 * k2_ + 2.0 * k3_ + k4_);
  return out->allFinite();
}

void ClosedLoop::Measure(const Eigen::VectorXd& x, Eigen::VectorXd* theta, Eigen::VectorXd* dtheta,
                         Eigen::VectorXd* q) const {
  const int n = plant_.dof();
  if (q) q->resize(n);
  for (int j = 0; j < n; ++j) {
    const bool series = plant_.motor_slot[j] >= 0;
    const double qm = x(j) + noise_q_(j);
    const double dqm = x(n + j) + noise_dq_(j);
    (*theta)(j) = series ? MotorAngle(plant_, x, j) + noise_theta_(j) : qm;
    (*dtheta)(j) = series ? MotorSpeed(plant_, x, j) + noise_dtheta_(j) : dqm;
    if (q) (*q)(j) = qm;
  }
}

void ClosedLoop::DrawNoise(double position_std, double velocity_std, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  if (position_std > 0.0) {
    for (int j = 0; j < plant_.dof(); ++j) {
      noise_q_(j) = position_std * normal(rng);
      noise_theta_(j) = position_std * normal(rng);
    }
  }
  if (velocity_std > 0.0) {
    for (int j = 0; j < plant_.dof(); ++j) {
      noise_dq_(j) = velocity_std * normal(rng);
      noise_dtheta_(j) = velocity_std * normal(rng);
    }
  }
}

double ClosedLoop::InverseMassDiagonal(int joint) const {
  Eigen::VectorXd e = Eigen::VectorXd::Zero(plant_.dof());
  e(joint) = 1.0;
  const Eigen::VectorXd column = data_.llt.solve(e);
  return column(joint);
}

// The arm on the reference at time t.
Eigen::VectorXd ReferenceState(const ArmPlant& plant, const ArmReference& reference, double t) {
  ReferencePoint p;
  EvaluateReference(reference, t, &p);
  return PlantState(plant, p.q, p.dq, p.theta, p.dtheta);
}

// Steps per period that keep ρ·dt <= accuracy, ρ the larger of the reference's bandwidth and
// the spectral radius of the closed loop's Jacobian (central differences) at kStepProbes points
// along the reference. The smoothed friction has its own, larger rate at zero velocity (τ_c /
// v_c over the joint's inertia), which the probes on the reference would miss; the arm passes
// through it only briefly, at the reversals, so it asks for stability, not accuracy:
// ρ_f·dt <= 1, well inside RK4's real-axis limit of 2.78.
int AutomaticSteps(const ArmPlant& plant, const ArmReference& reference, ClosedLoop& loop,
                   const SimArmOptions& options) {
  const int size = plant.state_size();
  double rho = ReferenceBandwidth(reference);
  double friction_rho = 0.0;
  Eigen::MatrixXd jacobian(size, size);
  Eigen::VectorXd plus(size), minus(size);
  for (int probe = 0; probe < kStepProbes; ++probe) {
    const double t = reference.period * probe / kStepProbes;
    const Eigen::VectorXd x = ReferenceState(plant, reference, t);
    bool ok = true;
    for (int i = 0; i < size && ok; ++i) {
      const double h = 1e-6 * std::max(1.0, std::fabs(x(i)));
      Eigen::VectorXd xp = x;
      xp(i) += h;
      ok = loop.Derivative(t, xp, &plus);
      xp(i) = x(i) - h;
      ok = ok && loop.Derivative(t, xp, &minus);
      jacobian.col(i) = (plus - minus) / (2.0 * h);
    }
    if (!ok || !loop.Derivative(t, x, &plus)) continue;
    for (int j = 0; j < plant.dof(); ++j) {
      friction_rho = std::max(
          friction_rho, plant.coulomb[j] / plant.friction_velocity * loop.InverseMassDiagonal(j));
    }
    const Eigen::EigenSolver<Eigen::MatrixXd> eigen(jacobian, false);
    rho = std::max(rho, eigen.eigenvalues().cwiseAbs().maxCoeff());
  }
  const double steps =
      std::ceil(reference.period * std::max(rho / options.step_accuracy, friction_rho));
  if (!(steps < kMaxAutomaticSteps)) return kMaxAutomaticSteps;
  return std::max(options.min_steps_per_cycle, static_cast<int>(steps));
}

}  // namespace springtune::drivers
