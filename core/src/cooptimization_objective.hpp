// The co-optimisation's objective as a function of the Fourier coefficients x of the
// trajectory: Σ_j min_{K_j} J_j(K_j; q(x)) on a uniform grid, with its exact gradient.
//
// Gradient. By the envelope theorem, d/dx min_K J = ∂J/∂x at K̂ (also where K̂ sits on a bound).
// ∂J/∂x runs backward through three links: the integrand's partials with respect to the
// joint's signals at each sample (q, q̇, q̈, f, ḟ, f̈: closed forms below), the dynamics'
// Jacobian ∂(f, ḟ, f̈)/∂(q, q̇, q̈, q⃛, q⁗) at the sample (forward mode: Taylor<2, Dual<5>>, one
// pass per joint), and the linear map from coefficients to q and its derivatives (the basis).
//
// JT. ℓ(x) has a kink; inside the objective it is replaced by
//   ℓ_ε(x) = η x + (1 − η) (x + sqrt(x² + ε²)) / 2,
// which makes min_K JT differentiable in x. ε starts at 1 % of the start's peak power and is
// tightened as the solve converges (trajectory_optimizer.cpp); the JT the optimiser compares
// and reports is always the exact one (ExactValue). SEA only (PEA JT: not yet).
//
// Layout of x, joint-major: [B_j, a_j1..a_jH, b_j1..b_jH] for j = 0..n−1.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "springtune/core/actuation.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/trajectory.hpp"

namespace springtune::internal {

class CoOptimizationObjective {
 public:
  // half_wave: the trajectories are half-wave symmetric, q(t + T/2) = 2c − q(t), and so is the
  // robot (f(2c − q, −q̇, −q̈) = −f(q, q̇, q̈)): every integrand is then T/2-periodic, and the
  // grid holds the first half of the `samples` (with the full period's weight doubled).
  CoOptimizationObjective(const RobotModel& arm, const Actuation& actuation, CostIndex index,
                          double period, int harmonics, int samples, bool half_wave = false);

  int dof() const { return arm_.dof(); }
  int harmonics() const { return harmonics_; }
  int samples() const { return samples_; }  // of the grid evaluated (half of it: half_wave)
  bool half_wave() const { return half_wave_; }
  int coefficients_per_joint() const { return 2 * harmonics_ + 1; }
  int num_coefficients() const { return dof() * coefficients_per_joint(); }
  double period() const { return period_; }

  FourierTrajectory ToTrajectory(const Eigen::VectorXd& x) const;
  // Coefficients of a trajectory, padded with zeros or truncated to this harmonic count.
  Eigen::VectorXd FromTrajectory(const FourierTrajectory& trajectory) const;

  // Row of d^r/dt^r [1, cos kΩt.., sin kΩt..] at t (2H + 1 entries).
  Eigen::RowVectorXd Basis(double t, int order) const;
  // The same on the grid: samples × (2H + 1).
  const Eigen::MatrixXd& GridBasis(int order) const { return basis_[order]; }

  // The smoothing width of ℓ for JT (fixed once from a reference trajectory).
  void SetSmoothing(double epsilon) { epsilon_ = epsilon; }
  double PowerScale(const Eigen::VectorXd& x) const;

  // The objective; with gradient when grad is not null. springs (optional) receives the
  // inner optimum per joint.
  double Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* grad,
                  std::vector<SpringSetting>* springs = nullptr,
                  Eigen::MatrixXd* hessian = nullptr) const;

  // J1 and J2 are sums of squares of residuals r = √w τ (or √w τω): their Gauss–Newton
  // Hessian 2 Jrᵀ Jr at K̂ is a positive semi-definite model of the reduced objective's
  // curvature. (Projecting the spring's direction out, as variable projection would, measured
  // worse.) The smoothed JT, γ τ² + ℓ_ε(τω), has the same model in its convex parts:
  // 2γ ∂τᵀ∂τ + ℓ_ε″(P) ∂Pᵀ∂P, which holds the kink's curvature; the secant term of the
  // Newton method (newton_solver.hpp) learns the rest.
  bool has_gauss_newton() const { return true; }

  // The objective with the exact index: for JT the unsmoothed ℓ at the global spring
  // optimum on the grid (what the result reports); J1 and J2 as Evaluate.
  double ExactValue(const Eigen::VectorXd& x) const;

  // Motor torque τ_j and speed ω_j on the grid at the optimal springs, with their total
  // derivatives by x (samples × n(2H + 1) per joint). The springs move with x: where K̂ is
  // interior, the implicit function theorem on the inner optimality condition gives
  // ∂θ̂/∂x = −φ_θθ⁻¹ φ_θx (θ = u for an SEA, (K, p) for a PEA, reduced to the free ones).
  struct MotorMotionJacobian {
    std::vector<Eigen::VectorXd> tau, omega;
    std::vector<Eigen::MatrixXd> dtau, domega;
  };
  MotorMotionJacobian MotorMotionWithJacobian(const Eigen::VectorXd& x) const;

 private:
  // Per joint and sample, the partials of the weighted integrand with respect to the
  // joint's signals.
  struct Partials {
    Eigen::VectorXd q, dq, ddq, f, df, ddf;
    Eigen::VectorXd tau, omega;  // at the optimum
    double u = 0.0;              // SEA 1/K̂ (0: rigid)
    double K = 0.0;              // PEA K̂
  };
  double JointValue(const JointSignals& s, int joint, SpringSetting* spring,
                    Partials* partials) const;
  Kinematics KinematicsOf(const Eigen::VectorXd& x) const;
  void DynamicsJacobian(const Kinematics& kin, Eigen::MatrixXd* dyn) const;

  RobotModel arm_;
  Actuation actuation_;
  CostIndex index_;
  double period_;
  int harmonics_;
  int samples_;
  bool half_wave_;
  double epsilon_ = 0.0;
  Eigen::MatrixXd basis_[5];
};

}  // namespace springtune::internal
