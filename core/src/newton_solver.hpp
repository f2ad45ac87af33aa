// A dense, damped Newton method for the co-optimisation's problems without inequalities: the
// joint waypoints are eliminated exactly (trajectory_optimizer.cpp), and what remains are the
// Cartesian waypoints, a few kinematic equalities c(y) = 0. The method stays on them: each
// step lies in their null space and is moved back by Gauss–Newton (a feasible-point method;
// the equalities cost microseconds beside the objective), with the Lagrangian's curvature
// from least-squares multipliers. Ipopt stays for the problems whose joint or motor limits
// bind (trajectory_optimizer.cpp chooses).
//
// Why not Ipopt here: on Table III at 7 harmonics Ipopt spent as long in itself (MUMPS,
// barrier bookkeeping, ~0.45 ms per iteration) as in the objective; on ~30 variables a dense
// Cholesky costs microseconds.
//
// The model Hessian. The problem's own Hessian (the Gauss–Newton model of J1 and J2) misses
// the residuals' curvature, which is large here (the energy does not go to zero), so
// Gauss–Newton alone converges linearly. A structured secant term S (Dennis, Gay and Welsch,
// "An adaptive nonlinear least-squares algorithm", the NL2SOL update) learns that curvature:
// B = G + S with S s = y − G s after every step. Without a Hessian (JT) B is plain BFGS.
// Steps solve (B + λ D) s = −g by Cholesky with Levenberg–Marquardt damping λ (raised until
// B + λ D is positive definite and the step decreases f), then an Armijo backtracking.
//
// Convergence: the Newton decrement ½ gᵀ (B + λ D)⁻¹ g below tolerance · |f| (a relative
// accuracy of the objective), or a step that no longer changes f beyond rounding.
#pragma once

#include <Eigen/Core>
#include <functional>

#include "ipopt_adapter.hpp"

namespace springtune::internal {

// Minimises problem.Objective subject to its constraints, which must all be equalities
// (lower = upper), from start. on_iteration gets
// (iteration, objective, 0). Never throws from the problem's evaluations: a non-finite value
// is treated as a failed step.
//
// admissible (optional) keeps the iterates inside a region (the joint and motor limits): a
// trial outside it is cut back like one that does not decrease f. When the region's boundary
// stops the search (a limit binds) the outcome is kInfeasible with message kLimitBinds, at the
// best admissible point found, for Ipopt to finish from.
inline constexpr const char* kLimitBinds = "a limit binds";
NlpOutcome SolveWithNewton(NlpProblem& problem, const Eigen::VectorXd& start,
                           const NlpSettings& settings,
                           const std::function<bool(const Eigen::VectorXd&)>& admissible = {});

}  // namespace springtune::internal
