// The co-optimisation as the NLP Ipopt and the Newton method see (trajectory_optimizer.hpp):
// the free variables y of the coefficients x = x0 + Z y, in which the linear waypoint
// equalities (LinearEqualities) hold for every y; the objective Σ_j min_K J_j; the joint
// limits on the grid and the motor's torque and speed limits as inequalities; the Cartesian
// waypoints left after ResolveWaypoints as equalities p(q(t_i)) = point.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "cooptimization_objective.hpp"
#include "ipopt_adapter.hpp"
#include "springtune/core/model.hpp"
#include "springtune/core/trajectory_optimizer.hpp"

namespace springtune::internal {

// The waypoint equalities that are linear in the coefficients, A x = b: q_j(t_i) = value and,
// at rest, q̇_j(t_i) = 0.
void LinearEqualities(const CoOptimizationObjective& obj, const std::vector<Waypoint>& wps,
                      Eigen::MatrixXd* A, Eigen::VectorXd* b);

// The problem Ipopt sees: y ↦ x = x0 + Z y (the waypoint equalities hold for every y), with
// the joint limits on the grid and the Cartesian waypoints left after ResolveWaypoints.
// Holds references to obj, arm and wps: they must outlive it.
class CoOptimizationNlp : public NlpProblem {
 public:
  CoOptimizationNlp(const CoOptimizationObjective& obj, const RobotModel& arm,
                    const TrajectoryTask& task, const std::vector<Waypoint>& wps,
                    Eigen::VectorXd x0, Eigen::MatrixXd Z, bool with_limits = true);

  int num_variables() const override { return static_cast<int>(Z_.cols()); }
  // Rows of joint and motor limits (inequalities; the rest are Cartesian equalities).
  int num_limit_rows() const {
    return static_cast<int>(L_.rows()) + static_cast<int>(motor_rows_.size()) * obj_.samples();
  }
  int num_constraints() const override {
    return static_cast<int>(L_.rows()) +
           arm_.point_dimension() * static_cast<int>(cartesian_.size()) +
           static_cast<int>(motor_rows_.size()) * obj_.samples();
  }

  void ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override;

  // Ipopt asks for f at trial points and for ∇f and the Hessian at accepted ones: the value
  // alone is cheap; gradient and Hessian come from one pass and are cached together.
  double Objective(const Eigen::VectorXd& y, Eigen::VectorXd* grad) override;

  void Constraints(const Eigen::VectorXd& y, Eigen::VectorXd* g, Eigen::MatrixXd* jac) override;

  // Chosen by measurement (bench/optimize_bench, 6 harmonics, median of 10): Table III 18.1 ms
  // (15 iterations) with L-BFGS, 48.7 ms (27) with a variable-projection Gauss–Newton model,
  // 12.5 ms (10) with plain Gauss–Newton; the three-link task 2503 ms (500, iteration limit),
  // 133 ms (45) and 55 ms (32). So: Gauss–Newton for J1 and J2, L-BFGS for JT.
  bool has_hessian() const override { return obj_.has_gauss_newton(); }

  void LagrangianHessian(const Eigen::VectorXd& y, double sigma, const Eigen::VectorXd& lambda,
                         Eigen::MatrixXd* h) override;

  double MaxViolation(const Eigen::VectorXd& y) { return Violation(y, false, 0.0); }
  // The limit rows alone (the Cartesian equalities left out).
  double LimitViolation(const Eigen::VectorXd& y) { return Violation(y, true, 0.0); }
  // Whether a limit row is within `margin` of its bound (relative to the bound).
  bool LimitActive(const Eigen::VectorXd& y, double margin) {
    return Violation(y, true, margin) > 0.0;
  }

 private:
  double Violation(const Eigen::VectorXd& y, bool limits_only, double margin);
  void Derivatives(const Eigen::VectorXd& y);

  const CoOptimizationObjective& obj_;
  const RobotModel& arm_;
  const std::vector<Waypoint>& wps_;
  Eigen::VectorXd x0_;
  Eigen::MatrixXd Z_;
  Eigen::MatrixXd L_, LZ_;
  Eigen::VectorXd Lx0_, lower_, upper_;
  std::vector<int> cartesian_;
  struct MotorRow {
    int joint;
    bool speed;  // false: torque
    double limit;
  };
  std::vector<MotorRow> motor_rows_;
  bool motion_valid_ = false;
  Eigen::VectorXd y_motion_;
  CoOptimizationObjective::MotorMotionJacobian motion_;

  bool cached_ = false;
  Eigen::VectorXd y_cache_, grad_cache_;
  Eigen::MatrixXd hess_cache_;  // in x
  double value_cache_ = 0.0;
  bool value_valid_ = false;
  Eigen::VectorXd y_value_;
  double value_ = 0.0;
};

}  // namespace springtune::internal
