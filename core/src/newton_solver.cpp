// The damped Newton method (newton_solver.hpp).
#include "newton_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

namespace springtune::internal {
namespace {

using Clock = std::chrono::steady_clock;

struct Point {
  Eigen::VectorXd y;
  double f = 0.0;
  Eigen::VectorXd g;       // ∇f
  Eigen::MatrixXd C;       // the equalities' Jacobian
  Eigen::VectorXd lambda;  // their multipliers (least squares on ∇f + Cᵀλ = 0)
  Eigen::MatrixXd W;       // the problem's Hessian model of the Lagrangian
};

class Newton {
 public:
  Newton(NlpProblem& problem, const NlpSettings& settings,
         const std::function<bool(const Eigen::VectorXd&)>& admissible)
      : problem_(problem),
        settings_(settings),
        admissible_(admissible),
        m_(problem.num_constraints()) {
    Eigen::VectorXd hi;
    problem.ConstraintBounds(&target_, &hi);
  }

  // c(y) − target: the equalities' residual.
  bool Residual(const Eigen::VectorXd& y, Eigen::VectorXd* c, Eigen::MatrixXd* jac) {
    if (m_ == 0) {
      c->resize(0);
      if (jac) jac->resize(0, y.size());
      return true;
    }
    try {
      problem_.Constraints(y, c, jac);
    } catch (const std::exception&) {
      return false;
    }
    *c -= target_;
    return c->allFinite() && (!jac || jac->allFinite());
  }

  // Moves y onto c(y) = 0 by Gauss–Newton with minimum-norm steps (the equalities are a few
  // kinematic ones, cheap beside the objective). False when it does not get there.
  bool Restore(Eigen::VectorXd* y) {
    if (m_ == 0) return true;
    Eigen::VectorXd c;
    Eigen::MatrixXd C;
    for (int k = 0; k < 30; ++k) {
      if (!Residual(*y, &c, &C)) return false;
      if (c.cwiseAbs().maxCoeff() <= kRestored) return true;
      *y -= C.completeOrthogonalDecomposition().solve(c);
    }
    return Residual(*y, &c, nullptr) && c.cwiseAbs().maxCoeff() <= kRestored;
  }

  bool Evaluate(Point* p, bool derivatives) {
    try {
      p->f = problem_.Objective(p->y, derivatives ? &p->g : nullptr);
      if (!std::isfinite(p->f)) return false;
      if (!derivatives) return true;
      if (!p->g.allFinite()) return false;
      Eigen::VectorXd c;
      if (!Residual(p->y, &c, &p->C)) return false;
      p->lambda = m_ > 0 ? Eigen::VectorXd(-(p->C.transpose()).colPivHouseholderQr().solve(p->g))
                         : Eigen::VectorXd();
      if (problem_.has_hessian()) {
        problem_.LagrangianHessian(p->y, 1.0, p->lambda, &p->W);
        if (!p->W.allFinite()) return false;
      }
      return true;
    } catch (const std::exception&) {
      return false;
    }
  }

  // The equalities' null space at p: n × (n − rank C).
  static Eigen::MatrixXd NullSpace(const Point& p, Eigen::Index n) {
    if (p.C.rows() == 0) return Eigen::MatrixXd::Identity(n, n);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(p.C.transpose());
    const Eigen::Index rank = qr.rank();
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(n, n);
    return Q.rightCols(n - rank);
  }

  NlpOutcome Solve(const Eigen::VectorXd& start) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(settings_.time_limit_s));
    const Eigen::Index n = start.size();
    const bool structured = problem_.has_hessian();
    NlpOutcome out;
    Point x;
    x.y = start;
    auto finish = [&](NlpStatus status, std::string message) {
      out.status = status;
      out.message = std::move(message);
      out.x = x.y;
      out.objective = x.f;
      return out;
    };
    if (!Restore(&x.y)) return finish(NlpStatus::kInfeasible, "cannot meet the equalities");
    if (admissible_ && !admissible_(x.y)) {
      x.y = start;
      return finish(NlpStatus::kInfeasible, "the start is outside the limits");
    }
    if (!Evaluate(&x, true)) return finish(NlpStatus::kFailed, "the objective is not finite");
    const double scale = settings_.objective_scale;
    // Converged when the model promises less than this relative decrease: Ipopt's tolerance
    // is on the scaled gradient, and the decrement is quadratic in the gradient.
    const double enough = std::max(1e2 * settings_.tolerance * settings_.tolerance, 1e-15);
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);  // the secant term, or B itself (BFGS)
    bool bfgs_started = false;
    // NL2SOL starts with Gauss–Newton.
    bool use_secant = settings_.secant == NlpSettings::Secant::kAlways;
    double lambda = 0.0;
    int cuts_in_a_row = 0;
    for (int iter = 0;; ++iter) {
      if (settings_.on_iteration && !settings_.on_iteration(iter, x.f, 0.0)) {
        return finish(NlpStatus::kStopped, "stopped");
      }
      Eigen::MatrixXd B;
      if (structured) {
        B = use_secant ? Eigen::MatrixXd(x.W + S) : x.W;
      } else if (bfgs_started) {
        B = S;
      } else {
        // BFGS's first step: steepest descent sized to decrease f by ~1 % of itself.
        const double gg = x.g.squaredNorm();
        B = Eigen::MatrixXd::Identity(n, n) *
            (gg > 0.0 ? gg / (0.02 * std::fabs(x.f) + 1e-300) : 1.0);
      }
      // In the equalities' null space N (all of R^n without equalities).
      const bool reduced = m_ > 0;
      const Eigen::MatrixXd N = reduced ? NullSpace(x, n) : Eigen::MatrixXd();
      const Eigen::MatrixXd Br = reduced ? Eigen::MatrixXd(N.transpose() * B * N) : B;
      const Eigen::VectorXd gr = reduced ? Eigen::VectorXd(N.transpose() * x.g) : x.g;
      // Marquardt's scaling: damping in proportion to each direction's own curvature.
      Eigen::VectorXd D = Br.diagonal().cwiseAbs();
      const double dmax = D.size() > 0 ? D.maxCoeff() : 1.0;
      D = D.cwiseMax(1e-12 * std::max(dmax, 1e-300));
      bool accepted = false;
      Point trial;
      for (int attempt = 0; attempt < 40 && !accepted; ++attempt) {
        if (Clock::now() > deadline) return finish(NlpStatus::kTimeLimit, "time limit reached");
        Eigen::MatrixXd A = Br;
        A.diagonal() += lambda * D;
        const Eigen::LLT<Eigen::MatrixXd> llt(A);
        if (llt.info() != Eigen::Success) {
          lambda = std::max(4.0 * lambda, 1e-6);
          continue;
        }
        const Eigen::VectorXd d = -llt.solve(gr);
        const Eigen::VectorXd s = reduced ? Eigen::VectorXd(N * d) : d;
        const double slope = x.g.dot(s);  // < 0
        const double decrement = -0.5 * slope;
        if (!(decrement * scale > enough)) {
          ++out.iterations;
          return finish(NlpStatus::kSolved, "");
        }
        // Armijo backtracking along s, each trial moved back onto the equalities.
        double alpha = 1.0;
        bool cut = false;  // a trial left the admissible region
        for (int k = 0; k < 8; ++k, alpha *= 0.5) {
          trial.y = x.y + alpha * s;
          if (!Restore(&trial.y)) continue;
          if (admissible_ && !admissible_(trial.y)) {
            cut = true;
            continue;
          }
          if (Evaluate(&trial, false) && trial.f <= x.f + 1e-4 * alpha * slope) {
            accepted = true;
            break;
          }
        }
        if (cut) ++cuts_in_a_row;
        if (cut && (!accepted || cuts_in_a_row >= 3)) {
          // The boundary, not the model, limits the steps: an inequality binds.
          if (accepted && Evaluate(&trial, false)) x = std::move(trial);
          ++out.iterations;
          return finish(NlpStatus::kInfeasible, kLimitBinds);
        }
        if (!cut) cuts_in_a_row = 0;
        if (!accepted) {
          // Rounding: no decrease is left to find, and the model promised less than 1e-10 of
          // the objective: as converged as the objective's own rounding allows.
          if (decrement * scale <= 1e4 * enough) {
            ++out.iterations;
            return finish(NlpStatus::kSolved, "converged to the rounding of the objective");
          }
          lambda = std::max(10.0 * lambda, 1e-4);
          continue;
        }
        const double predicted = -(slope + 0.5 * s.dot(B * s));
        double actual = x.f - trial.f;
        if (alpha == 1.0 && actual > predicted) {
          // Beyond what the model promised: f curves down where the (positive) model cannot,
          // as it does leaving a saddle (the symmetric optimum of the previous harmonic
          // count); go further along s while f keeps falling.
          Point further;
          for (int k = 0; k < 4; ++k) {
            further.y = x.y + (2.0 * alpha) * s;
            if (!Restore(&further.y) || (admissible_ && !admissible_(further.y)) ||
                !Evaluate(&further, false) || !(further.f < trial.f)) {
              break;
            }
            alpha *= 2.0;
            trial.y = further.y;
            trial.f = further.f;
          }
          actual = x.f - trial.f;
        }
        // The model's quality decides the damping of the next step.
        if (alpha >= 1.0 && predicted > 0.0 && actual >= 0.75 * predicted) {
          lambda = lambda < 1e-6 ? 0.0 : lambda / 4.0;
        } else if (alpha < 1.0 || actual < 0.25 * predicted) {
          lambda = std::max(2.0 * lambda, 1e-6);
        }
        if (!Evaluate(&trial, true)) {
          accepted = false;
          lambda = std::max(10.0 * lambda, 1e-4);
        }
      }
      if (!accepted) return finish(NlpStatus::kFailed, "no step decreases the objective");
      // The curvature the model missed, from the change of ∇L along the step (the multipliers
      // held at the new ones).
      const Eigen::VectorXd step = trial.y - x.y;
      Eigen::VectorXd dg = trial.g - x.g;
      if (m_ > 0) dg += (trial.C - x.C).transpose() * trial.lambda;
      const double sy = step.dot(dg);
      if (structured && settings_.secant == NlpSettings::Secant::kAdaptive) {
        // NL2SOL's choice of model for the next step: the one, with or without the secant
        // term, whose prediction of this step's decrease came nearer to the decrease.
        const double linear = x.g.dot(step);
        const double Ws = step.dot(x.W * step);
        const double actual = x.f - trial.f;
        const double gauss_newton = -(linear + 0.5 * Ws);
        const double augmented = -(linear + 0.5 * (Ws + step.dot(S * step)));
        use_secant = std::fabs(augmented - actual) < std::fabs(gauss_newton - actual);
      }
      if (structured) {
        // NL2SOL's sized, symmetric secant update of the residual curvature.
        const Eigen::VectorXd ysharp = dg - trial.W * step;
        const double sSs = step.dot(S * step);
        if (sSs != 0.0) S *= std::min(1.0, std::fabs(step.dot(ysharp) / sSs));
        if (sy > 0.0 && settings_.secant != NlpSettings::Secant::kOff) {
          const Eigen::VectorXd r = ysharp - S * step;
          S += (r * dg.transpose() + dg * r.transpose()) / sy -
               (r.dot(step) / (sy * sy)) * (dg * dg.transpose());
        }
      } else if (sy > 1e-12 * step.norm() * dg.norm()) {
        if (!bfgs_started) {
          S = Eigen::MatrixXd::Identity(n, n) * (dg.squaredNorm() / sy);
          bfgs_started = true;
        }
        const Eigen::VectorXd Ss = S * step;
        S += dg * dg.transpose() / sy - Ss * Ss.transpose() / step.dot(Ss);
      }
      x = std::move(trial);
      ++out.iterations;
      if (out.iterations >= settings_.max_iterations) {
        return finish(NlpStatus::kIterationLimit, "iteration limit reached");
      }
    }
  }

 private:
  static constexpr double kRestored = 1e-12;
  NlpProblem& problem_;
  const NlpSettings& settings_;
  const std::function<bool(const Eigen::VectorXd&)>& admissible_;
  Eigen::Index m_;
  Eigen::VectorXd target_;
};

}  // namespace

NlpOutcome SolveWithNewton(NlpProblem& problem, const Eigen::VectorXd& start,
                           const NlpSettings& settings,
                           const std::function<bool(const Eigen::VectorXd&)>& admissible) {
  return Newton(problem, settings, admissible).Solve(start);
}

}  // namespace springtune::internal
