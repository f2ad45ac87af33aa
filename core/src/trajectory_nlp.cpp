// The co-optimisation's NLP in the free coefficients (trajectory_nlp.hpp).
#include "trajectory_nlp.hpp"

#include <algorithm>
#include <cmath>

#include "springtune/core/kinematics.hpp"
#include "waypoint_kinematics.hpp"

namespace springtune::internal {

// The waypoint equalities that are linear in the coefficients: q_j(t_i) = value and, at rest,
// q̇_j(t_i) = 0. Rows × n(2H + 1).
void LinearEqualities(const CoOptimizationObjective& obj, const std::vector<Waypoint>& wps,
                      Eigen::MatrixXd* A, Eigen::VectorXd* b) {
  const int n = obj.dof();
  const int P = obj.coefficients_per_joint();
  std::vector<Eigen::RowVectorXd> rows;
  std::vector<double> rhs;
  auto add = [&](int joint, const Eigen::RowVectorXd& basis, double value) {
    Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(obj.num_coefficients());
    row.segment(joint * P, P) = basis;
    rows.push_back(row);
    rhs.push_back(value);
  };
  for (const Waypoint& w : wps) {
    const Eigen::RowVectorXd b0 = obj.Basis(w.time, 0);
    const Eigen::RowVectorXd b1 = obj.Basis(w.time, 1);
    for (int j = 0; j < n; ++j) {
      if (w.q) add(j, b0, (*w.q)(j));
      if (w.rest) add(j, b1, 0.0);
    }
  }
  A->resize(static_cast<Eigen::Index>(rows.size()), obj.num_coefficients());
  b->resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    A->row(static_cast<Eigen::Index>(r)) = rows[r];
    (*b)(static_cast<Eigen::Index>(r)) = rhs[r];
  }
}

CoOptimizationNlp::CoOptimizationNlp(const CoOptimizationObjective& obj, const RobotModel& arm,
                                     const TrajectoryTask& task, const std::vector<Waypoint>& wps,
                                     Eigen::VectorXd x0, Eigen::MatrixXd Z, bool with_limits)
    : obj_(obj), arm_(arm), wps_(wps), x0_(std::move(x0)), Z_(std::move(Z)) {
  const int n = obj.dof();
  const int P = obj.coefficients_per_joint();
  const int M = obj.samples();
  // Joint limits: rows Φ0(t_m) on joint j's block, as a linear map of x, then of y.
  std::vector<int> joints;
  for (int j = 0; with_limits && j < static_cast<int>(task.joint_limits.size()); ++j) {
    const JointLimit& l = task.joint_limits[j];
    if (std::isfinite(l.min) || std::isfinite(l.max)) joints.push_back(j);
  }
  L_ = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(joints.size()) * M, obj.num_coefficients());
  lower_.resize(L_.rows());
  upper_.resize(L_.rows());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const int j = joints[i];
    for (int m = 0; m < M; ++m) {
      const Eigen::Index r = static_cast<Eigen::Index>(i) * M + m;
      L_.block(r, j * P, 1, P) = obj.GridBasis(0).row(m);
      lower_(r) = task.joint_limits[j].min;
      upper_(r) = task.joint_limits[j].max;
    }
  }
  LZ_ = L_ * Z_;
  Lx0_ = L_ * x0_;
  for (std::size_t i = 0; i < wps.size(); ++i) {
    if (wps[i].point && !wps[i].q) cartesian_.push_back(static_cast<int>(i));
  }
  for (int j = 0; with_limits && j < n; ++j) {
    if (j < static_cast<int>(task.torque_limit.size()) && std::isfinite(task.torque_limit[j])) {
      motor_rows_.push_back({j, false, task.torque_limit[j]});
    }
    if (j < static_cast<int>(task.speed_limit.size()) && std::isfinite(task.speed_limit[j])) {
      motor_rows_.push_back({j, true, task.speed_limit[j]});
    }
  }
}

void CoOptimizationNlp::ConstraintBounds(Eigen::VectorXd* lo, Eigen::VectorXd* hi) const {
  *lo = Eigen::VectorXd::Zero(num_constraints());
  *hi = Eigen::VectorXd::Zero(num_constraints());
  lo->head(L_.rows()) = lower_;
  hi->head(L_.rows()) = upper_;
  const int M = obj_.samples();
  Eigen::Index r = num_constraints() - static_cast<Eigen::Index>(motor_rows_.size()) * M;
  for (const MotorRow& row : motor_rows_) {
    lo->segment(r, M).setConstant(-row.limit);
    hi->segment(r, M).setConstant(row.limit);
    r += M;
  }
}

double CoOptimizationNlp::Objective(const Eigen::VectorXd& y, Eigen::VectorXd* grad) {
  if (!grad) {
    if (!(value_valid_ && y == y_value_)) {
      value_ = obj_.Evaluate(x0_ + Z_ * y, nullptr);
      y_value_ = y;
      value_valid_ = true;
    }
    return value_;
  }
  Derivatives(y);
  *grad = grad_cache_;
  return value_cache_;
}

void CoOptimizationNlp::Constraints(const Eigen::VectorXd& y, Eigen::VectorXd* g,
                                    Eigen::MatrixXd* jac) {
  const int rows = num_constraints();
  g->resize(rows);
  g->head(L_.rows()) = Lx0_ + LZ_ * y;
  if (jac) {
    jac->resize(rows, Z_.cols());
    jac->topRows(L_.rows()) = LZ_;
  }
  const Eigen::VectorXd x = x0_ + Z_ * y;
  if (!motor_rows_.empty()) {
    // |τ_j| and |ω_j| at the optimal springs, which move with the trajectory.
    const int M = obj_.samples();
    if (!(motion_valid_ && y == y_motion_)) {  // g and its Jacobian come at the same y
      motion_ = obj_.MotorMotionWithJacobian(x);
      y_motion_ = y;
      motion_valid_ = true;
    }
    const auto& motion = motion_;
    Eigen::Index r = rows - static_cast<Eigen::Index>(motor_rows_.size()) * M;
    for (const MotorRow& row : motor_rows_) {
      g->segment(r, M) = row.speed ? motion.omega[row.joint] : motion.tau[row.joint];
      if (jac) {
        jac->middleRows(r, M) =
            (row.speed ? motion.domega[row.joint] : motion.dtau[row.joint]) * Z_;
      }
      r += M;
    }
  }
  if (cartesian_.empty()) return;
  const int dims = arm_.point_dimension();
  Eigen::Index r = L_.rows();
  for (int i : cartesian_) {
    const Waypoint& w = wps_[i];
    const Eigen::RowVectorXd b0 = obj_.Basis(w.time, 0);
    const Eigen::VectorXd q = internal::JointsAtBasis(x, b0);
    const Eigen::Vector3d p = TipPosition(arm_, q);
    g->segment(r, dims) = (p - *w.point).head(dims);
    if (jac) {
      jac->middleRows(r, dims) = internal::TipJacobianInCoefficients(arm_, q, b0, dims) * Z_;
    }
    r += dims;
  }
}

void CoOptimizationNlp::LagrangianHessian(const Eigen::VectorXd& y, double sigma,
                                          const Eigen::VectorXd& lambda, Eigen::MatrixXd* h) {
  const Eigen::VectorXd x = x0_ + Z_ * y;
  Derivatives(y);
  Eigen::MatrixXd Hx = sigma * hess_cache_;
  // The Cartesian equalities: Σ_c λ_c ∂²p_c/∂x∂x (waypoint_kinematics.hpp).
  const int dims = arm_.point_dimension();
  Eigen::Index r = L_.rows();
  for (int i : cartesian_) {
    Eigen::Vector3d weights = Eigen::Vector3d::Zero();
    weights.head(dims) = lambda.segment(r, dims);
    r += dims;
    const Eigen::RowVectorXd b0 = obj_.Basis(wps_[i].time, 0);
    internal::AddTipHessianInCoefficients(arm_, internal::JointsAtBasis(x, b0), b0, weights, &Hx);
  }
  *h = Z_.transpose() * Hx * Z_;
}

double CoOptimizationNlp::Violation(const Eigen::VectorXd& y, bool limits_only, double margin) {
  Eigen::VectorXd g;
  Constraints(y, &g, nullptr);
  Eigen::VectorXd lo, hi;
  ConstraintBounds(&lo, &hi);
  const Eigen::Index cartesian_end =
      L_.rows() + arm_.point_dimension() * static_cast<Eigen::Index>(cartesian_.size());
  double worst = 0.0;
  for (Eigen::Index i = 0; i < g.size(); ++i) {
    if (limits_only && i >= L_.rows() && i < cartesian_end) continue;
    const double slack_lo = margin * (1.0 + std::fabs(lo(i)));
    const double slack_hi = margin * (1.0 + std::fabs(hi(i)));
    worst = std::max({worst, lo(i) + slack_lo - g(i), g(i) - hi(i) + slack_hi});
  }
  return worst;
}

void CoOptimizationNlp::Derivatives(const Eigen::VectorXd& y) {
  if (cached_ && y == y_cache_) return;
  const Eigen::VectorXd x = x0_ + Z_ * y;
  Eigen::VectorXd gx;
  value_cache_ = obj_.Evaluate(x, &gx, nullptr, has_hessian() ? &hess_cache_ : nullptr);
  grad_cache_ = Z_.transpose() * gx;
  y_cache_ = y;
  cached_ = true;
}

}  // namespace springtune::internal
