// The Ipopt bridge (core/src/ipopt_adapter.hpp) on Hock–Schittkowski problem 71, the problem of
// Ipopt's own examples/hs071_cpp:
//   min x1 x4 (x1 + x2 + x3) + x3  s.t.  x1 x2 x3 x4 ≥ 25,  x1² + x2² + x3² + x4² = 40,
//   1 ≤ x ≤ 5,  from x = (1, 5, 5, 1);
// known optimum f* = 17.0140173 at x* = (1, 4.7429994, 3.8211503, 1.3794082) (as published, to 9
// digits: Ipopt's own hs071_cpp ends at 17.014017140224, 1.6e-7 below). The bridge has no
// variable bounds, so the box is four more constraint rows. Solved with the exact Lagrangian
// Hessian (whose lower triangle the bridge hands over) and with L-BFGS; and the bridge's
// outcomes: a stop from the progress callback, the time limit, and an evaluation that throws
// (caught: Ipopt sees an evaluation error, the caller a failed status).
#include "ipopt_adapter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace springtune::internal {
namespace {

const Eigen::Vector4d kOptimum(1.0, 4.7429994, 3.8211503, 1.3794082);
constexpr double kOptimalValue = 17.0140173;

class Hs071 : public NlpProblem {
 public:
  explicit Hs071(bool hessian) : hessian_(hessian) {}

  int num_variables() const override { return 4; }
  int num_constraints() const override { return 6; }
  void ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const override {
    lo->resize(6);
    hi->resize(6);
    *lo << 25.0, 40.0, 1.0, 1.0, 1.0, 1.0;
    *hi << std::numeric_limits<double>::infinity(), 40.0, 5.0, 5.0, 5.0, 5.0;
  }
  double Objective(const Eigen::VectorXd& x, Eigen::VectorXd* grad) override {
    ++evaluations;
    if (throw_from_evaluation > 0 && evaluations >= throw_from_evaluation) {
      throw std::runtime_error("an evaluation that fails");
    }
    const double s = x(0) + x(1) + x(2);
    if (grad) {
      grad->resize(4);
      *grad << x(3) * (s + x(0)), x(0) * x(3), x(0) * x(3) + 1.0, x(0) * s;
    }
    return x(0) * x(3) * s + x(2);
  }
  void Constraints(const Eigen::VectorXd& x, Eigen::VectorXd* g, Eigen::MatrixXd* jac) override {
    g->resize(6);
    (*g)(0) = x.prod();
    (*g)(1) = x.squaredNorm();
    g->tail(4) = x;
    if (jac) {
      jac->resize(6, 4);
      jac->row(0) << x(1) * x(2) * x(3), x(0) * x(2) * x(3), x(0) * x(1) * x(3), x(0) * x(1) * x(2);
      jac->row(1) = 2.0 * x.transpose();
      jac->bottomRows(4).setIdentity();
    }
  }
  bool has_hessian() const override { return hessian_; }
  // σ ∇²f + λ0 ∇²(x1 x2 x3 x4) + λ1 ∇²|x|² (the box rows are linear), full and symmetric.
  void LagrangianHessian(const Eigen::VectorXd& x, double sigma, const Eigen::VectorXd& lambda,
                         Eigen::MatrixXd* h) override {
    Eigen::Matrix4d f = Eigen::Matrix4d::Zero();
    f(0, 0) = 2.0 * x(3);
    f(1, 0) = f(2, 0) = x(3);
    f(3, 0) = 2.0 * x(0) + x(1) + x(2);
    f(3, 1) = f(3, 2) = x(0);
    Eigen::Matrix4d product = Eigen::Matrix4d::Zero();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < r; ++c) {
        double v = 1.0;
        for (int k = 0; k < 4; ++k) {
          if (k != r && k != c) v *= x(k);
        }
        product(r, c) = v;
      }
    }
    const Eigen::Matrix4d lower = sigma * f + lambda(0) * product;
    *h = lower + lower.transpose();
    h->diagonal() = sigma * f.diagonal() + Eigen::Vector4d::Constant(2.0 * lambda(1));
  }

  int evaluations = 0;
  int throw_from_evaluation = 0;  // > 0: Objective throws from that evaluation on

 private:
  bool hessian_;
};

NlpSettings Settings() {
  NlpSettings s;
  s.max_iterations = 200;
  s.tolerance = 1e-9;
  s.time_limit_s = 30.0;
  return s;
}

const Eigen::Vector4d kStart(1.0, 5.0, 5.0, 1.0);

TEST(IpoptAdapter, Hs071WithTheExactHessianReachesTheKnownOptimum) {
  for (double scale : {1.0, 0.05}) {  // obj_scaling_factor must not change the answer
    Hs071 problem(true);
    NlpSettings settings = Settings();
    settings.objective_scale = scale;
    const NlpOutcome out = SolveWithIpopt(problem, kStart, settings);
    EXPECT_EQ(out.status, NlpStatus::kSolved) << out.message;
    EXPECT_NEAR(out.objective, kOptimalValue, 2e-7) << "scale " << scale;
    EXPECT_LE((out.x - kOptimum).cwiseAbs().maxCoeff(), 1e-6) << out.x.transpose();
    EXPECT_LE(out.infeasibility, 1e-8);
    EXPECT_GT(out.iterations, 0);
    EXPECT_LE(out.iterations, 30);
  }
}

TEST(IpoptAdapter, Hs071WithLbfgsReachesTheKnownOptimum) {
  Hs071 problem(false);
  const NlpOutcome out = SolveWithIpopt(problem, kStart, Settings());
  EXPECT_EQ(out.status, NlpStatus::kSolved) << out.message;
  EXPECT_NEAR(out.objective, kOptimalValue, 1e-6);
  EXPECT_LE((out.x - kOptimum).cwiseAbs().maxCoeff(), 1e-5) << out.x.transpose();
  EXPECT_LE(out.infeasibility, 1e-8);
}

TEST(IpoptAdapter, TheProgressCallbackStopsTheSolve) {
  Hs071 problem(true);
  NlpSettings settings = Settings();
  int calls = 0;
  settings.on_iteration = [&](int iteration, double objective, double infeasibility) {
    ++calls;
    EXPECT_TRUE(std::isfinite(objective) && std::isfinite(infeasibility));
    return iteration < 2;
  };
  const NlpOutcome out = SolveWithIpopt(problem, kStart, settings);
  EXPECT_EQ(out.status, NlpStatus::kStopped) << out.message;
  EXPECT_EQ(calls, 3);  // iterations 0, 1 and 2
  EXPECT_EQ(out.iterations, 2);
  EXPECT_EQ(out.x.size(), 4);
}

TEST(IpoptAdapter, AnExpiredTimeLimitIsReportedAsSuch) {
  Hs071 problem(true);
  NlpSettings settings = Settings();
  settings.time_limit_s = 1e-9;
  const NlpOutcome out = SolveWithIpopt(problem, kStart, settings);
  EXPECT_EQ(out.status, NlpStatus::kTimeLimit) << out.message;
  EXPECT_EQ(out.message, "time limit reached");
}

TEST(IpoptAdapter, AnEvaluationThatThrowsFailsTheSolveWithoutEscaping) {
  Hs071 problem(true);
  problem.throw_from_evaluation = 1;
  NlpOutcome out;
  EXPECT_NO_THROW(out = SolveWithIpopt(problem, kStart, Settings()));
  EXPECT_EQ(out.status, NlpStatus::kFailed) << out.message;
  EXPECT_GE(problem.evaluations, 1);
}

}  // namespace
}  // namespace springtune::internal
