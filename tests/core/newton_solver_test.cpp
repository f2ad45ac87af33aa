// The damped Newton method (core/src/newton_solver.hpp) on problems with known optima:
// Rosenbrock's function as least squares (Gauss–Newton model, optimum (1, 1), f = 0); a
// quadratic on the unit circle (optimum (2, 1)/√5); the same quadratic kept inside a half-plane
// that cuts its minimum off (the limit binds: kLimitBinds at an admissible, better point);
// BFGS without a Hessian; a stop from the progress callback.
#include "newton_solver.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace springtune::internal {
namespace {

// f = r1² + r2², r1 = 10 (y1 − y0²), r2 = 1 − y0; Hessian model 2 JᵀJ.
class Rosenbrock : public NlpProblem {
 public:
  explicit Rosenbrock(bool hessian) : hessian_(hessian) {}
  int num_variables() const override { return 2; }
  int num_constraints() const override { return 0; }
  void ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override {
    lo->resize(0);
    hi->resize(0);
  }
  double Objective(const Eigen::VectorXd& y, Eigen::VectorXd* grad) override {
    const Eigen::Vector2d r(10.0 * (y(1) - y(0) * y(0)), 1.0 - y(0));
    if (grad) *grad = 2.0 * Jacobian(y).transpose() * r;
    return r.squaredNorm();
  }
  void Constraints(const Eigen::VectorXd&, Eigen::VectorXd* g, Eigen::MatrixXd*) override {
    g->resize(0);
  }
  bool has_hessian() const override { return hessian_; }
  void LagrangianHessian(const Eigen::VectorXd& y, double sigma, const Eigen::VectorXd&,
                         Eigen::MatrixXd* h) override {
    const Eigen::Matrix2d J = Jacobian(y);
    *h = 2.0 * sigma * J.transpose() * J;
  }

 private:
  static Eigen::Matrix2d Jacobian(const Eigen::VectorXd& y) {
    Eigen::Matrix2d J;
    J << -20.0 * y(0), 10.0, -1.0, 0.0;
    return J;
  }
  bool hessian_;
};

// f = (y0 − 2)² + (y1 − 1)², optionally with y0² + y1² = 1.
class CircleQuadratic : public NlpProblem {
 public:
  explicit CircleQuadratic(bool on_circle) : on_circle_(on_circle) {}
  int num_variables() const override { return 2; }
  int num_constraints() const override { return on_circle_ ? 1 : 0; }
  void ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override {
    *lo = Eigen::VectorXd::Ones(num_constraints());
    *hi = *lo;
  }
  double Objective(const Eigen::VectorXd& y, Eigen::VectorXd* grad) override {
    const Eigen::Vector2d d = y - Eigen::Vector2d(2.0, 1.0);
    if (grad) *grad = 2.0 * d;
    return d.squaredNorm();
  }
  void Constraints(const Eigen::VectorXd& y, Eigen::VectorXd* g, Eigen::MatrixXd* jac) override {
    g->resize(num_constraints());
    if (on_circle_) (*g)(0) = y.squaredNorm();
    if (jac) {
      jac->resize(num_constraints(), 2);
      if (on_circle_) jac->row(0) = 2.0 * y.transpose();
    }
  }
  bool has_hessian() const override { return true; }
  void LagrangianHessian(const Eigen::VectorXd&, double sigma, const Eigen::VectorXd& lambda,
                         Eigen::MatrixXd* h) override {
    const double l = lambda.size() > 0 ? lambda(0) : 0.0;
    *h = (2.0 * sigma + 2.0 * l) * Eigen::Matrix2d::Identity();
  }

 private:
  bool on_circle_;
};

NlpSettings Settings() {
  NlpSettings s;
  s.max_iterations = 200;
  s.tolerance = 1e-10;
  s.time_limit_s = 10.0;
  return s;
}

TEST(NewtonSolver, RosenbrockWithTheGaussNewtonModel) {
  Rosenbrock problem(true);
  const NlpOutcome out = SolveWithNewton(problem, Eigen::Vector2d(-1.2, 1.0), Settings());
  EXPECT_EQ(out.status, NlpStatus::kSolved) << out.message;
  EXPECT_NEAR(out.x(0), 1.0, 1e-8);
  EXPECT_NEAR(out.x(1), 1.0, 1e-8);
  EXPECT_LT(out.objective, 1e-14);
}

TEST(NewtonSolver, RosenbrockWithBfgsWithoutAHessian) {
  Rosenbrock problem(false);
  NlpSettings settings = Settings();
  settings.objective_scale = 1.0 / 24.2;  // f at the start
  const NlpOutcome out = SolveWithNewton(problem, Eigen::Vector2d(-1.2, 1.0), settings);
  EXPECT_EQ(out.status, NlpStatus::kSolved) << out.message;
  EXPECT_NEAR(out.x(0), 1.0, 1e-5);
  EXPECT_NEAR(out.x(1), 1.0, 1e-5);
}

TEST(NewtonSolver, StaysOnTheEqualitiesAndFindsTheNearestPointOfTheCircle) {
  CircleQuadratic problem(true);
  const NlpOutcome out = SolveWithNewton(problem, Eigen::Vector2d(0.0, -1.5), Settings());
  EXPECT_EQ(out.status, NlpStatus::kSolved) << out.message;
  EXPECT_NEAR(out.x(0), 2.0 / std::sqrt(5.0), 1e-8);
  EXPECT_NEAR(out.x(1), 1.0 / std::sqrt(5.0), 1e-8);
  EXPECT_NEAR(out.x.squaredNorm(), 1.0, 1e-12);
}

TEST(NewtonSolver, ABindingLimitStopsItAtAnAdmissibleBetterPoint) {
  CircleQuadratic problem(false);
  const auto inside = [](const Eigen::VectorXd& y) { return y(0) <= 0.5; };
  const Eigen::Vector2d start(0.0, 0.0);
  const NlpOutcome out = SolveWithNewton(problem, start, Settings(), inside);
  EXPECT_EQ(out.status, NlpStatus::kInfeasible);
  EXPECT_EQ(out.message, kLimitBinds);
  EXPECT_TRUE(inside(out.x));
  EXPECT_LT(out.objective, problem.Objective(start, nullptr));
  // Without the limit the same start reaches the minimum in one Newton step.
  const NlpOutcome free = SolveWithNewton(problem, start, Settings());
  EXPECT_EQ(free.status, NlpStatus::kSolved);
  EXPECT_NEAR(free.x(0), 2.0, 1e-12);
  EXPECT_LE(free.iterations, 2);
}

TEST(NewtonSolver, AStartOutsideTheLimitsIsReportedAsSuch) {
  CircleQuadratic problem(false);
  const auto inside = [](const Eigen::VectorXd& y) { return y(0) <= 0.5; };
  const NlpOutcome out = SolveWithNewton(problem, Eigen::Vector2d(1.0, 0.0), Settings(), inside);
  EXPECT_EQ(out.status, NlpStatus::kInfeasible);
  EXPECT_NE(out.message, kLimitBinds);
  EXPECT_EQ(out.x, Eigen::VectorXd(Eigen::Vector2d(1.0, 0.0)));
}

TEST(NewtonSolver, TheProgressCallbackStopsIt) {
  Rosenbrock problem(true);
  NlpSettings settings = Settings();
  int calls = 0;
  settings.on_iteration = [&](int, double, double) { return ++calls < 3; };
  const NlpOutcome out = SolveWithNewton(problem, Eigen::Vector2d(-1.2, 1.0), settings);
  EXPECT_EQ(out.status, NlpStatus::kStopped);
  EXPECT_EQ(calls, 3);
}

}  // namespace
}  // namespace springtune::internal
