// The Ipopt bridge (ipopt_adapter.hpp).
#include "ipopt_adapter.hpp"

#include <IpIpoptApplication.hpp>
#include <IpIpoptCalculatedQuantities.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <chrono>
#include <exception>
#include <string>

namespace springtune::internal {
namespace {

using Ipopt::Index;
using Ipopt::Number;
using Clock = std::chrono::steady_clock;

class Tnlp : public Ipopt::TNLP {
 public:
  Tnlp(NlpProblem& problem, const Eigen::VectorXd& start, const NlpSettings& settings)
      : problem_(problem),
        start_(start),
        settings_(settings),
        deadline_(Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(settings.time_limit_s))) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = problem_.num_variables();
    m = problem_.num_constraints();
    nnz_jac_g = n * m;
    nnz_h_lag = problem_.has_hessian() ? n * (n + 1) / 2 : 0;
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = -2e19;
      x_u[i] = 2e19;
    }
    Eigen::VectorXd lo, hi;
    problem_.ConstraintBounds(&lo, &hi);
    for (Index i = 0; i < m; ++i) {
      g_l[i] = std::isfinite(lo(i)) ? lo(i) : -2e19;
      g_u[i] = std::isfinite(hi(i)) ? hi(i) : 2e19;
    }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*, Index,
                          bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    Eigen::Map<Eigen::VectorXd>(x, n) = start_;
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    return Guard(
        [&] { obj_value = problem_.Objective(Eigen::Map<const Eigen::VectorXd>(x, n), nullptr); });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return Guard([&] {
      Eigen::VectorXd g;
      problem_.Objective(Eigen::Map<const Eigen::VectorXd>(x, n), &g);
      Eigen::Map<Eigen::VectorXd>(grad_f, n) = g;
    });
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return Guard([&] {
      Eigen::VectorXd v;
      problem_.Constraints(Eigen::Map<const Eigen::VectorXd>(x, n), &v, nullptr);
      Eigen::Map<Eigen::VectorXd>(g, m) = v;
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index r = 0; r < m; ++r) {
        for (Index c = 0; c < n; ++c, ++k) {
          iRow[k] = r;
          jCol[k] = c;
        }
      }
      return true;
    }
    return Guard([&] {
      Eigen::VectorXd v;
      Eigen::MatrixXd J;
      problem_.Constraints(Eigen::Map<const Eigen::VectorXd>(x, n), &v, &J);
      Index k = 0;
      for (Index r = 0; r < m; ++r) {
        for (Index c = 0; c < n; ++c) values[k++] = J(r, c);
      }
    });
  }

  bool eval_h(Index n, const Number* x, bool, Number obj_factor, Index m, const Number* lambda,
              bool, Index, Index* iRow, Index* jCol, Number* values) override {
    if (values == nullptr) {  // the lower triangle, row by row
      Index k = 0;
      for (Index r = 0; r < n; ++r) {
        for (Index c = 0; c <= r; ++c, ++k) {
          iRow[k] = r;
          jCol[k] = c;
        }
      }
      return true;
    }
    return Guard([&] {
      Eigen::MatrixXd H;
      const Eigen::VectorXd l =
          m > 0 ? Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(lambda, m)) : Eigen::VectorXd();
      problem_.LagrangianHessian(Eigen::Map<const Eigen::VectorXd>(x, n), obj_factor, l, &H);
      Index k = 0;
      for (Index r = 0; r < n; ++r) {
        for (Index c = 0; c <= r; ++c) values[k++] = H(r, c);
      }
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    // max_cpu_time counts CPU seconds, at Ipopt's own convergence checks only: the caller's
    // wall-clock limit is checked here once an iteration, in every mode (restoration too).
    if (Clock::now() > deadline_) {
      timed_out_ = true;
      return false;
    }
    if (!settings_.on_iteration) return true;
    try {
      return settings_.on_iteration(iter, obj_value, inf_pr);
    } catch (...) {
      return false;
    }
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities* cq) override {
    x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
    objective_ = obj_value;
    if (cq != nullptr) infeasibility_ = cq->curr_constraint_violation();
  }

  Eigen::VectorXd x_;
  bool timed_out_ = false;
  double objective_ = 0.0;
  double infeasibility_ = 0.0;
  int iterations_ = 0;

 private:
  template <typename F>
  bool Guard(F f) {
    try {
      f();
      return true;
    } catch (...) {
      return false;
    }
  }

  NlpProblem& problem_;
  Eigen::VectorXd start_;
  const NlpSettings& settings_;
  Clock::time_point deadline_;
};

}  // namespace

NlpOutcome SolveWithIpopt(NlpProblem& problem, const Eigen::VectorXd& start,
                          const NlpSettings& settings) {
  NlpOutcome out;
  Ipopt::SmartPtr<Tnlp> nlp = new Tnlp(problem, start, settings);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetIntegerValue("print_level", 0);
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetStringValue("hessian_approximation",
                                 problem.has_hessian() ? "exact" : "limited-memory");
  app->Options()->SetIntegerValue("max_iter", settings.max_iterations);
  app->Options()->SetNumericValue("tol", settings.tolerance);
  app->Options()->SetNumericValue("max_cpu_time", settings.time_limit_s);
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetNumericValue("obj_scaling_factor", settings.objective_scale);
  // The KKT systems here are tiny and dense, and MUMPS's per-call fixed costs dominate: its
  // scaling passes and Ipopt's iterative refinement solves are switched off (measured with
  // bench/optimize_bench: Table III 8.5–13.3 -> 7.7–7.8 ms median, the three-link task
  // 28–41 -> 26 ms, same iterations and objectives).
  app->Options()->SetIntegerValue("mumps_scaling", 0);
  app->Options()->SetIntegerValue("mumps_permuting_scaling", 0);
  app->Options()->SetIntegerValue("min_refinement_steps", 0);
  app->Options()->SetIntegerValue("max_refinement_steps", 0);
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);
  out.iterations = nlp->iterations_;
  out.x = nlp->x_.size() == start.size() ? nlp->x_ : start;
  out.objective = nlp->objective_;
  out.infeasibility = nlp->infeasibility_;
  switch (status) {
    case Ipopt::Solve_Succeeded:
      out.status = NlpStatus::kSolved;
      out.message = "optimal to the tolerance";
      break;
    case Ipopt::Solved_To_Acceptable_Level:
      out.status = NlpStatus::kAcceptable;
      out.message = "solved to Ipopt's acceptable level";
      break;
    case Ipopt::Maximum_Iterations_Exceeded:
      out.status = NlpStatus::kIterationLimit;
      out.message = "iteration limit reached";
      break;
    case Ipopt::Maximum_CpuTime_Exceeded:
      out.status = NlpStatus::kTimeLimit;
      out.message = "time limit reached";
      break;
    case Ipopt::User_Requested_Stop:
      out.status = nlp->timed_out_ ? NlpStatus::kTimeLimit : NlpStatus::kStopped;
      out.message = nlp->timed_out_ ? "time limit reached" : "stopped on request";
      break;
    case Ipopt::Infeasible_Problem_Detected:
      out.status = NlpStatus::kInfeasible;
      out.message = "Ipopt found the constraints locally infeasible";
      break;
    default:
      out.status = NlpStatus::kFailed;
      out.message = "Ipopt failed (status " + std::to_string(static_cast<int>(status)) + ")";
      break;
  }
  return out;
}

}  // namespace springtune::internal
