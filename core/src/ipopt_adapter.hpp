// A thin, private bridge to Ipopt (its examples/hs071_cpp pattern): a problem object that
// knows nothing of Ipopt, a TNLP that only maps raw arrays onto it, and one call that solves.
// Callbacks never let an exception escape (they return false, which Ipopt treats as an
// evaluation error). Not thread-safe: see trajectory_optimizer.hpp. Ipopt prints nothing
// (print_level 0). Tested on Hock–Schittkowski 71 (tests/core/ipopt_adapter_test.cpp); the
// derivatives it is handed are tested directly against central differences (the objective,
// the motor motion, the waypoint kinematics), not with Ipopt's derivative checker, whose
// report goes only to the process's stdout.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>

namespace springtune::internal {

// min f(x) s.t. g_l <= g(x) <= g_u, with a dense constraint Jacobian (the problems are small).
class NlpProblem {
 public:
  virtual ~NlpProblem() = default;
  virtual int num_variables() const = 0;
  virtual int num_constraints() const = 0;
  virtual void ConstraintBounds(Eigen::VectorXd* lower, Eigen::VectorXd* upper) const = 0;
  // The objective; the gradient too when grad is not null.
  virtual double Objective(const Eigen::VectorXd& x, Eigen::VectorXd* grad) = 0;
  // g(x), and its Jacobian (num_constraints × num_variables) when jac is not null.
  virtual void Constraints(const Eigen::VectorXd& x, Eigen::VectorXd* g, Eigen::MatrixXd* jac) = 0;
  // The Hessian of the Lagrangian σ f + Σ λ_i g_i (a model of it is fine); problems without
  // one return false from has_hessian and are solved with L-BFGS.
  virtual bool has_hessian() const { return false; }
  virtual void LagrangianHessian(const Eigen::VectorXd& /*x*/, double /*sigma*/,
                                 const Eigen::VectorXd& /*lambda*/, Eigen::MatrixXd* /*h*/) {}
};

struct NlpSettings {
  int max_iterations = 500;
  double tolerance = 1e-8;
  double time_limit_s = 60.0;
  double objective_scale = 1.0;  // Ipopt's obj_scaling_factor: brings the objective near 1
  // The Newton method (newton_solver.hpp) only: whether the steps use the secant term that
  // learns the curvature the Hessian model misses: never, always, or as NL2SOL chooses (the
  // model, with or without it, that predicted the last step's decrease better).
  enum class Secant { kOff, kAdaptive, kAlways };
  Secant secant = Secant::kAdaptive;
  // Per iteration: (iteration, objective, primal infeasibility); false stops the solve.
  std::function<bool(int, double, double)> on_iteration;
};

enum class NlpStatus {
  kSolved,
  kAcceptable,
  kIterationLimit,
  kTimeLimit,
  kStopped,
  kInfeasible,
  kFailed
};

struct NlpOutcome {
  NlpStatus status = NlpStatus::kFailed;
  std::string message;
  int iterations = 0;
  Eigen::VectorXd x;
  double objective = 0.0;
  double infeasibility = 0.0;
};

NlpOutcome SolveWithIpopt(NlpProblem& problem, const Eigen::VectorXd& start,
                          const NlpSettings& settings);

}  // namespace springtune::internal
