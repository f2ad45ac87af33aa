// The co-optimisation objective and its exact gradient (cooptimization_objective.hpp).
#include "cooptimization_objective.hpp"

#include <Eigen/LU>
#include <array>
#include <cmath>
#include <stdexcept>

#include "harmonic_derivatives.hpp"
#include "scalar_minimize.hpp"
#include "springtune/core/dual.hpp"
#include "springtune/core/optimal_spring.hpp"
#include "springtune/core/rnea.hpp"
#include "springtune/core/taylor.hpp"

namespace springtune::internal {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// ℓ_ε and its derivative.
double SmoothLoss(double x, double eta, double eps) {
  return eta * x + (1.0 - eta) * 0.5 * (x + std::sqrt(x * x + eps * eps));
}
double SmoothLossSlope(double x, double eta, double eps) {
  return eta + (1.0 - eta) * 0.5 * (1.0 + x / std::sqrt(x * x + eps * eps));
}
double SmoothLossCurvature(double x, double eta, double eps) {
  const double r = std::sqrt(x * x + eps * eps);
  return (1.0 - eta) * 0.5 * eps * eps / (r * r * r);
}

// Row r (r = 0..4) of `rows`: d^r/dt^r [1, cos kΩt.., sin kΩt..] at t, the sine and cosine
// of each harmonic computed once for the five orders (harmonic_derivatives.hpp).
void BasisOrders(double t, int H, double w, Eigen::MatrixXd* rows) {
  rows->setZero();
  (*rows)(0, 0) = 1.0;
  for (int k = 1; k <= H; ++k) {
    const double kw = k * w;
    const HarmonicRates rates(kw);
    const double c = std::cos(kw * t);
    const double sn = std::sin(kw * t);
    double of_cos[5];
    double of_sin[5];
    HarmonicDerivatives(c, -sn, rates, of_cos);
    HarmonicDerivatives(sn, c, rates, of_sin);
    for (int r = 0; r < 5; ++r) {
      (*rows)(r, k) = of_cos[r];
      (*rows)(r, H + k) = of_sin[r];
    }
  }
}

}  // namespace

CoOptimizationObjective::CoOptimizationObjective(const RobotModel& arm, const Actuation& actuation,
                                                 CostIndex index, double period, int harmonics,
                                                 int samples, bool half_wave)
    : arm_(arm),
      actuation_(actuation),
      index_(index),
      period_(period),
      harmonics_(harmonics),
      samples_(half_wave ? samples / 2 : samples),
      half_wave_(half_wave) {
  if (index == CostIndex::kJT && actuation.type == ActuatorType::kPea) {
    throw std::invalid_argument(
        "the trajectory optimiser supports JT for SEA actuators only (PEA: use J1 or J2)");
  }
  // The grid's rows t_m = T m / samples.
  Eigen::MatrixXd rows(5, coefficients_per_joint());
  for (auto& b : basis_) b.resize(samples_, coefficients_per_joint());
  for (int m = 0; m < samples_; ++m) {
    BasisOrders(period * m / samples, harmonics, kTwoPi / period, &rows);
    for (int r = 0; r < 5; ++r) basis_[r].row(m) = rows.row(r);
  }
}

Eigen::RowVectorXd CoOptimizationObjective::Basis(double t, int order) const {
  Eigen::MatrixXd rows(5, coefficients_per_joint());
  BasisOrders(t, harmonics_, kTwoPi / period_, &rows);
  return rows.row(order);
}

FourierTrajectory CoOptimizationObjective::ToTrajectory(const Eigen::VectorXd& x) const {
  const int n = dof();
  const int H = harmonics_;
  const int P = coefficients_per_joint();
  FourierTrajectory t;
  t.period = period_;
  t.offset.resize(n);
  t.cos_coeff.resize(n, H);
  t.sin_coeff.resize(n, H);
  for (int j = 0; j < n; ++j) {
    t.offset(j) = x(j * P);
    for (int k = 0; k < H; ++k) {
      t.cos_coeff(j, k) = x(j * P + 1 + k);
      t.sin_coeff(j, k) = x(j * P + 1 + H + k);
    }
  }
  return t;
}

Eigen::VectorXd CoOptimizationObjective::FromTrajectory(const FourierTrajectory& t) const {
  const int H = harmonics_;
  const int P = coefficients_per_joint();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(num_coefficients());
  for (int j = 0; j < dof(); ++j) {
    x(j * P) = t.offset(j);
    for (int k = 0; k < std::min(H, t.harmonics()); ++k) {
      x(j * P + 1 + k) = t.cos_coeff(j, k);
      x(j * P + 1 + H + k) = t.sin_coeff(j, k);
    }
  }
  return x;
}

Kinematics CoOptimizationObjective::KinematicsOf(const Eigen::VectorXd& x) const {
  const int n = dof();
  const int P = coefficients_per_joint();
  const Eigen::Map<const Eigen::MatrixXd> X(x.data(), P, n);  // column j: joint j's coefficients
  Kinematics kin;
  kin.period = period_;
  for (int r = 0; r < 5; ++r) kin.d[r] = (basis_[r] * X).transpose();
  return kin;
}

double CoOptimizationObjective::PowerScale(const Eigen::VectorXd& x) const {
  const Kinematics kin = KinematicsOf(x);
  const LoadProfile load = ComputeLoad(arm_, kin);
  double scale = 0.0;
  for (int j = 0; j < dof(); ++j) {
    const JointSignals s = ExtractJoint(kin, load, j, actuation_.joints[j].motor_inertia);
    scale = std::max(scale, s.a.cwiseProduct(s.dq).cwiseAbs().maxCoeff());
  }
  return scale;
}

double CoOptimizationObjective::JointValue(const JointSignals& s, int joint, SpringSetting* spring,
                                           Partials* partials) const {
  const JointActuator& a = actuation_.joints[joint];
  const ActuatorType type = actuation_.type;
  SpringOptimum opt;
  double eta = 0.0, gamma = 0.0;
  if (index_ == CostIndex::kJT) {
    // Global minimum of the exact trapezoidal JT, then the nearby minimum of the smoothed one.
    opt = OptimalSpring(s, type, a, CostIndex::kJT, false);
    eta = a.motor->recovery;
    gamma = a.motor->copper_weight();
    const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
    const double hi = 1.0 / a.k_min;
    const double eps = epsilon_;
    auto slope = [&](double u) {
      double d = 0.0;
      for (int m = 0; m < s.samples(); ++m) {
        const double tau = s.a(m) + u * s.b(m);
        const double om = s.dq(m) + u * s.df(m);
        d += 2.0 * gamma * tau * s.b(m) +
             SmoothLossSlope(tau * om, eta, eps) * (s.b(m) * om + tau * s.df(m));
      }
      return d;
    };
    const double u0 = std::isfinite(opt.spring.stiffness) ? 1.0 / opt.spring.stiffness : 0.0;
    const double u = MinimizeNear(slope, std::clamp(u0, lo, hi), lo, hi);
    opt.spring.stiffness = u > 0.0 ? 1.0 / u : kInfinity;
    if (u >= hi) opt.spring.stiffness = a.k_min;
    if (u <= lo) opt.spring.stiffness = a.k_max;
  } else {
    opt = OptimalSpring(s, type, a, index_);
  }
  *spring = opt.spring;
  Eigen::VectorXd tau, omega;
  MotorMotion(s, type, opt.spring, &tau, &omega);
  const double w = s.weight;
  const int M = s.samples();
  Eigen::VectorXd g_tau(M), g_omega(M);
  double value = 0.0;
  for (int m = 0; m < M; ++m) {
    const double P = tau(m) * omega(m);
    switch (index_) {
      case CostIndex::kJ2:
        value += tau(m) * tau(m);
        g_tau(m) = 2.0 * tau(m);
        g_omega(m) = 0.0;
        break;
      case CostIndex::kJ1:
        value += P * P;
        g_tau(m) = 2.0 * P * omega(m);
        g_omega(m) = 2.0 * P * tau(m);
        break;
      case CostIndex::kJT: {
        const double l1 = SmoothLossSlope(P, eta, epsilon_);
        value += gamma * tau(m) * tau(m) + SmoothLoss(P, eta, epsilon_);
        g_tau(m) = 2.0 * gamma * tau(m) + l1 * omega(m);
        g_omega(m) = l1 * tau(m);
        break;
      }
    }
  }
  if (partials) {
    // τ and ω in terms of the joint's signals (actuation.hpp), times the quadrature weight.
    const double Jm = s.motor_inertia;
    const bool sea = type == ActuatorType::kSea && std::isfinite(opt.spring.stiffness);
    const bool pea = type == ActuatorType::kPea;
    const double u = sea ? 1.0 / opt.spring.stiffness : 0.0;
    const double K = pea ? opt.spring.stiffness : 0.0;
    partials->f = w * g_tau;
    partials->ddq = w * Jm * g_tau;
    partials->ddf = w * u * Jm * g_tau;
    partials->q = w * K * g_tau;
    partials->dq = w * g_omega;
    partials->df = w * u * g_omega;
    partials->tau = tau;
    partials->omega = omega;
    partials->u = u;
    partials->K = K;
  }
  return w * value;
}

namespace {

// The dynamics' Jacobian at every sample in one forward pass per sample: 3n directions, the
// partials by q_k, q̇_k, q̈_k, seeded on the Taylor series' constant term only. Their series
// coefficients A_i = (1/i!) dⁱ/dtⁱ ∂f/∂z are all the chain rule needs: the coefficient
// F_i = f^(i)/i! of f(z(t)) depends on z's coefficient Z_l through A_{i−l} (Griewank &
// Walther, "Evaluating Derivatives", §13.2), and Z_l of z = q^(o) (o = 0, 1, 2) is
// q^(l+o)/l!, so
//   ∂F_i/∂q_k^(r) = Σ_{l + o = r, l ≤ i} A_{i−l}[o, k] / l!.
// Against one pass per joint with five directions (q_k^(0..4)), this computes the value part
// once per sample and 3n rather than 5n derivative directions (measured: bench_optimize).
template <int N3>
void JacobianPasses(const RobotModel& arm, const Kinematics& kin, Eigen::MatrixXd* dyn) {
  const int n = N3 / 3;
  const int M = kin.samples();
  using D = Dual<N3>;
  using T = Taylor<2, D>;
  DynamicsData<T> data(arm);
  std::vector<T> q(n), dq(n), ddq(n), f(n);
  for (int m = 0; m < M; ++m) {
    for (int j = 0; j < n; ++j) {
      q[j].c = {D(kin.d[0](j, m)), D(kin.d[1](j, m)), D(0.5 * kin.d[2](j, m))};
      dq[j].c = {D(kin.d[1](j, m)), D(kin.d[2](j, m)), D(0.5 * kin.d[3](j, m))};
      ddq[j].c = {D(kin.d[2](j, m)), D(kin.d[3](j, m)), D(0.5 * kin.d[4](j, m))};
      q[j].c[0].d[j] = 1.0;
      dq[j].c[0].d[n + j] = 1.0;
      ddq[j].c[0].d[2 * n + j] = 1.0;
    }
    InverseDynamics(arm, data, q.data(), dq.data(), ddq.data(), f.data());
    for (int j = 0; j < n; ++j) {
      const std::array<D, 3>& F = f[j].c;
      for (int k = 0; k < n; ++k) {
        // A[i][o]: the series coefficient i of ∂f_j/∂(q_k^(o)).
        auto A = [&](int i, int o) { return F[i].d[o * n + k]; };
        double* row0 = &(*dyn)(m * 3 * n + 3 * j, 5 * k);
        const Eigen::Index stride = dyn->rows();
        auto put = [&](int s, int r, double v) { row0[s + r * stride] = v; };
        // f: F_0.  ḟ: F_1.  f̈: 2 F_2.
        put(0, 0, A(0, 0));
        put(0, 1, A(0, 1));
        put(0, 2, A(0, 2));
        put(0, 3, 0.0);
        put(0, 4, 0.0);
        put(1, 0, A(1, 0));
        put(1, 1, A(1, 1) + A(0, 0));
        put(1, 2, A(1, 2) + A(0, 1));
        put(1, 3, A(0, 2));
        put(1, 4, 0.0);
        put(2, 0, 2.0 * A(2, 0));
        put(2, 1, 2.0 * (A(2, 1) + A(1, 0)));
        put(2, 2, 2.0 * (A(2, 2) + A(1, 1)) + A(0, 0));
        put(2, 3, 2.0 * A(1, 2) + A(0, 1));
        put(2, 4, A(0, 2));
      }
    }
  }
}

}  // namespace

void CoOptimizationObjective::DynamicsJacobian(const Kinematics& kin, Eigen::MatrixXd* dyn) const {
  // Row m·3n + 3j + s holds the derivatives of f_j (s = 0), ḟ_j (1), f̈_j (2) at sample m;
  // column 5k + r: by q_k^(r).
  const int n = dof();
  dyn->resize(static_cast<Eigen::Index>(3) * n * kin.samples(), 5 * n);
  switch (n) {
    case 1:
      return JacobianPasses<3>(arm_, kin, dyn);
    case 2:
      return JacobianPasses<6>(arm_, kin, dyn);
    case 3:
      return JacobianPasses<9>(arm_, kin, dyn);
    case 4:
      return JacobianPasses<12>(arm_, kin, dyn);
    case 5:
      return JacobianPasses<15>(arm_, kin, dyn);
    case 6:
      return JacobianPasses<18>(arm_, kin, dyn);
    case 7:
      return JacobianPasses<21>(arm_, kin, dyn);
    default:
      break;
  }
  // Longer chains: one pass per joint, five directions (q_k^(0..4)); q_k^(r) enters q.c[r],
  // dq.c[r−1], ddq.c[r−2], with the Taylor factor 1/2 on c[2].
  const int M = kin.samples();
  using D5 = Dual<5>;
  using T = Taylor<2, D5>;
  DynamicsData<T> data(arm_);
  std::vector<T> q(n), dq(n), ddq(n), f(n);
  for (int m = 0; m < M; ++m) {
    for (int k = 0; k < n; ++k) {
      for (int j = 0; j < n; ++j) {
        q[j].c = {D5(kin.d[0](j, m)), D5(kin.d[1](j, m)), D5(0.5 * kin.d[2](j, m))};
        dq[j].c = {D5(kin.d[1](j, m)), D5(kin.d[2](j, m)), D5(0.5 * kin.d[3](j, m))};
        ddq[j].c = {D5(kin.d[2](j, m)), D5(kin.d[3](j, m)), D5(0.5 * kin.d[4](j, m))};
      }
      q[k].c[0].d[0] = 1.0;
      q[k].c[1].d[1] = 1.0;
      dq[k].c[0].d[1] = 1.0;
      q[k].c[2].d[2] = 0.5;
      dq[k].c[1].d[2] = 1.0;
      ddq[k].c[0].d[2] = 1.0;
      dq[k].c[2].d[3] = 0.5;
      ddq[k].c[1].d[3] = 1.0;
      ddq[k].c[2].d[4] = 0.5;
      InverseDynamics(arm_, data, q.data(), dq.data(), ddq.data(), f.data());
      for (int j = 0; j < n; ++j) {
        for (int r = 0; r < 5; ++r) {
          (*dyn)(m * 3 * n + 3 * j, 5 * k + r) = f[j].c[0].d[r];
          (*dyn)(m * 3 * n + 3 * j + 1, 5 * k + r) = f[j].c[1].d[r];
          (*dyn)(m * 3 * n + 3 * j + 2, 5 * k + r) = 2.0 * f[j].c[2].d[r];
        }
      }
    }
  }
}

double CoOptimizationObjective::Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* grad,
                                         std::vector<SpringSetting>* springs,
                                         Eigen::MatrixXd* hessian) const {
  const int n = dof();
  const int M = samples_;
  const Kinematics kin = KinematicsOf(x);
  const LoadProfile load = ComputeLoad(arm_, kin);
  std::vector<Partials> partials(n);
  std::vector<SpringSetting> optimum(n);
  double total = 0.0;
  for (int j = 0; j < n; ++j) {
    const JointSignals s = ExtractJoint(kin, load, j, actuation_.joints[j].motor_inertia);
    total += JointValue(s, j, &optimum[j], (grad || hessian) ? &partials[j] : nullptr);
  }
  if (springs) *springs = optimum;
  if (!grad && !hessian) return total;
  const bool gauss_newton = hessian != nullptr && has_gauss_newton();
  // With the Hessian: ∂τ_j/∂q_k^(r) and ∂ω_j/∂q_k^(r) at every sample (columns k·5 + r).
  std::vector<Eigen::MatrixXd> dtau(gauss_newton ? n : 0), domega(gauss_newton ? n : 0);
  for (auto& m : dtau) m = Eigen::MatrixXd::Zero(M, 5 * n);
  for (auto& m : domega) m = Eigen::MatrixXd::Zero(M, 5 * n);

  // S[r](k, m): ∂J/∂(d^r q_k / dt^r) at sample m.
  Eigen::MatrixXd S[5];
  for (auto& Sr : S) Sr = Eigen::MatrixXd::Zero(n, M);
  for (int j = 0; j < n; ++j) {
    S[0].row(j) += partials[j].q.transpose();
    S[1].row(j) += partials[j].dq.transpose();
    S[2].row(j) += partials[j].ddq.transpose();
  }
  Eigen::MatrixXd dyn;
  DynamicsJacobian(kin, &dyn);
  for (int m = 0; m < M; ++m) {
    for (int k = 0; k < n; ++k) {
      for (int r = 0; r < 5; ++r) {
        double acc = 0.0;
        for (int j = 0; j < n; ++j) {
          const double df = dyn(m * 3 * n + 3 * j, 5 * k + r);
          const double ddf = dyn(m * 3 * n + 3 * j + 1, 5 * k + r);
          const double dddf = dyn(m * 3 * n + 3 * j + 2, 5 * k + r);
          acc += partials[j].f(m) * df + partials[j].df(m) * ddf + partials[j].ddf(m) * dddf;
          if (gauss_newton) {
            const double Jm = actuation_.joints[j].motor_inertia;
            dtau[j](m, 5 * k + r) = df + partials[j].u * Jm * dddf;
            domega[j](m, 5 * k + r) = partials[j].u * ddf;
          }
        }
        S[r](k, m) += acc;
      }
    }
  }
  const int P = coefficients_per_joint();
  if (grad) {
    grad->resize(num_coefficients());
    for (int k = 0; k < n; ++k) {
      Eigen::RowVectorXd g = Eigen::RowVectorXd::Zero(P);
      for (int r = 0; r < 5; ++r) g += S[r].row(k) * basis_[r];
      grad->segment(k * P, P) = g.transpose();
    }
  }
  if (hessian) {
    hessian->setZero(num_coefficients(), num_coefficients());
    if (!gauss_newton) return total;
    const double sw = std::sqrt(period_ / M);
    for (int j = 0; j < n; ++j) {
      const Partials& pj = partials[j];
      const double Jm = actuation_.joints[j].motor_inertia;
      for (int m = 0; m < M; ++m) {  // the joint's own q, q̇, q̈ enter τ and ω directly
        dtau[j](m, 5 * j + 2) += Jm;
        dtau[j](m, 5 * j + 0) += pj.K;
        domega[j](m, 5 * j + 1) += 1.0;
      }
      // Residual Jacobian over the coefficients: M × n(2H + 1); JT stacks two blocks,
      // √γ ∂τ and √(ℓ″/2) ∂P, so that 2 Jrᵀ Jr = 2γ ∂τᵀ∂τ + ℓ″ ∂Pᵀ∂P.
      const bool jt = index_ == CostIndex::kJT;
      Eigen::VectorXd tau_weight, power_weight;  // per sample
      if (jt) {
        const MotorModel& motor = *actuation_.joints[j].motor;
        tau_weight = Eigen::VectorXd::Constant(M, std::sqrt(motor.copper_weight()));
        power_weight.resize(M);
        for (int m = 0; m < M; ++m) {
          power_weight(m) = std::sqrt(
              0.5 * SmoothLossCurvature(pj.tau(m) * pj.omega(m), motor.recovery, epsilon_));
        }
      }
      Eigen::MatrixXd Jr = Eigen::MatrixXd::Zero(jt ? 2 * M : M, num_coefficients());
      for (int k = 0; k < n; ++k) {
        for (int r = 0; r < 5; ++r) {
          const auto dt = dtau[j].col(5 * k + r);
          const Eigen::VectorXd dp =
              pj.omega.cwiseProduct(dt) + pj.tau.cwiseProduct(domega[j].col(5 * k + r));
          if (index_ == CostIndex::kJ2) {
            Jr.middleCols(k * P, P) += dt.asDiagonal() * basis_[r];
          } else if (index_ == CostIndex::kJ1) {
            Jr.middleCols(k * P, P) += dp.asDiagonal() * basis_[r];
          } else {
            Jr.block(0, k * P, M, P) +=
                Eigen::VectorXd(tau_weight.cwiseProduct(dt)).asDiagonal() * basis_[r];
            Jr.block(M, k * P, M, P) +=
                Eigen::VectorXd(power_weight.cwiseProduct(dp)).asDiagonal() * basis_[r];
          }
        }
      }
      Jr *= sw;
      hessian->noalias() += 2.0 * Jr.transpose() * Jr;
    }
  }
  return total;
}

double CoOptimizationObjective::ExactValue(const Eigen::VectorXd& x) const {
  if (index_ != CostIndex::kJT) return Evaluate(x, nullptr);
  const Kinematics kin = KinematicsOf(x);
  const LoadProfile load = ComputeLoad(arm_, kin);
  double total = 0.0;
  for (int j = 0; j < dof(); ++j) {
    const JointActuator& a = actuation_.joints[j];
    const JointSignals s = ExtractJoint(kin, load, j, a.motor_inertia);
    total += OptimalSpring(s, actuation_.type, a, CostIndex::kJT, false).value;
  }
  return total;
}

CoOptimizationObjective::MotorMotionJacobian CoOptimizationObjective::MotorMotionWithJacobian(
    const Eigen::VectorXd& x) const {
  const int n = dof();
  const int M = samples_;
  const int P = coefficients_per_joint();
  const int N = num_coefficients();
  const Kinematics kin = KinematicsOf(x);
  const LoadProfile load = ComputeLoad(arm_, kin);
  Eigen::MatrixXd dyn;
  DynamicsJacobian(kin, &dyn);
  // Jacobian of q_j^(r) on the grid, and of f_j^(s) (s = 0, 1, 2).
  auto q_jac = [&](int j, int r) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(M, N);
    J.middleCols(j * P, P) = basis_[r];
    return J;
  };
  auto f_jac = [&](int j, int sdx) {
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(M, N);
    Eigen::VectorXd col(M);
    for (int k = 0; k < n; ++k) {
      for (int r = 0; r < 5; ++r) {
        for (int m = 0; m < M; ++m) col(m) = dyn(m * 3 * n + 3 * j + sdx, 5 * k + r);
        J.middleCols(k * P, P) += col.asDiagonal() * basis_[r];
      }
    }
    return J;
  };
  MotorMotionJacobian out;
  const double w = period_ / M;
  for (int j = 0; j < n; ++j) {
    const JointActuator& a = actuation_.joints[j];
    const JointSignals s = ExtractJoint(kin, load, j, a.motor_inertia);
    SpringSetting spring;
    Partials pj;
    JointValue(s, j, &spring, &pj);
    const double Jm = a.motor_inertia;
    // The index's integrand γ τ² + ℓ(P) and the derivatives of ℓ at each sample.
    double gamma = 0.0;
    Eigen::VectorXd power = pj.tau.cwiseProduct(pj.omega), l1(M), l2(M);
    for (int m = 0; m < M; ++m) {
      switch (index_) {
        case CostIndex::kJ2:
          gamma = 1.0;
          l1(m) = 0.0;
          l2(m) = 0.0;
          break;
        case CostIndex::kJ1:
          l1(m) = 2.0 * power(m);
          l2(m) = 2.0;
          break;
        case CostIndex::kJT:
          gamma = a.motor->copper_weight();
          l1(m) = SmoothLossSlope(power(m), a.motor->recovery, epsilon_);
          l2(m) = SmoothLossCurvature(power(m), a.motor->recovery, epsilon_);
          break;
      }
    }
    const Eigen::MatrixXd Jf = f_jac(j, 0), Jdf = f_jac(j, 1), Jddf = f_jac(j, 2);
    const Eigen::MatrixXd Jdq = q_jac(j, 1);
    Eigen::MatrixXd Jtau = Jm * q_jac(j, 2) + Jf;
    Eigen::MatrixXd Jomega = Jdq;
    if (actuation_.type == ActuatorType::kSea) {
      const double u = pj.u;
      Jtau += (u * Jm) * Jddf;
      Jomega += u * Jdf;
      const Eigen::MatrixXd Jb = Jm * Jddf;
      const double lo = std::isfinite(a.k_max) ? 1.0 / a.k_max : 0.0;
      const double hi = 1.0 / a.k_min;
      if (u > lo && u < hi) {
        Eigen::RowVectorXd phi_ux = Eigen::RowVectorXd::Zero(N);
        double phi_uu = 0.0;
        for (int m = 0; m < M; ++m) {
          const double tau = pj.tau(m), om = pj.omega(m), b = s.b(m), df = s.df(m);
          const double Pu = b * om + tau * df;
          const double h_tau = 2.0 * gamma * b + l2(m) * om * Pu + l1(m) * df;
          const double h_om = l2(m) * tau * Pu + l1(m) * b;
          const double h_b = 2.0 * gamma * tau + l1(m) * om;
          const double h_df = l1(m) * tau;
          phi_ux += w * (h_tau * Jtau.row(m) + h_om * Jomega.row(m) + h_b * Jb.row(m) +
                         h_df * Jdf.row(m));
          phi_uu += w * (2.0 * gamma * b * b + l2(m) * Pu * Pu + l1(m) * 2.0 * b * df);
        }
        if (phi_uu > 0.0) {
          const Eigen::RowVectorXd du = -phi_ux / phi_uu;
          Jtau += s.b * du;
          Jomega += s.df * du;
        }
      }
    } else {  // PEA: τ = a + K q − p, ω = q̇; θ = (K, p)
      const double K = pj.K;
      const double p = K * spring.preload;
      const Eigen::MatrixXd Jq = q_jac(j, 0);
      Jtau += K * Jq;
      Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
      Eigen::MatrixXd Hx = Eigen::MatrixXd::Zero(2, N);
      for (int m = 0; m < M; ++m) {
        const double tau = pj.tau(m), dq = s.dq(m);
        const Eigen::Vector2d v(s.q(m), -1.0);
        const double g = 2.0 * gamma * tau + l1(m) * dq;
        const double g_tau = 2.0 * gamma + l2(m) * dq * dq;
        const double g_dq = l2(m) * tau * dq + l1(m);
        H += w * g_tau * v * v.transpose();
        Hx += w * v * (g_tau * Jtau.row(m) + g_dq * Jdq.row(m));
        Hx.row(0) += w * g * Jq.row(m);
      }
      const bool k_fixed = K <= a.k_min || K >= a.k_max;
      const double scale = 1e-12 * (1.0 + std::fabs(p));
      const bool at_min = K > 0.0 && std::fabs(p - K * a.preload_min) <= scale;
      const bool at_max = K > 0.0 && std::fabs(p - K * a.preload_max) <= scale;
      Eigen::RowVectorXd dK = Eigen::RowVectorXd::Zero(N), dp = Eigen::RowVectorXd::Zero(N);
      if (!k_fixed && !at_min && !at_max) {
        const Eigen::Matrix2d Hi = H.inverse();
        if (Hi.allFinite()) {
          const Eigen::MatrixXd d = -Hi * Hx;
          dK = d.row(0);
          dp = d.row(1);
        }
      } else if (k_fixed && !at_min && !at_max && K > 0.0) {
        if (H(1, 1) > 0.0) dp = -Hx.row(1) / H(1, 1);
      } else if (!k_fixed && (at_min || at_max)) {
        const double qe = at_min ? a.preload_min : a.preload_max;
        const Eigen::Vector2d d(1.0, qe);
        const double hdd = d.dot(H * d);
        if (hdd > 0.0) {
          dK = -(d.transpose() * Hx) / hdd;
          dp = qe * dK;
        }
      }
      Jtau += s.q * dK - Eigen::VectorXd::Ones(M) * dp;
    }
    out.tau.push_back(pj.tau);
    out.omega.push_back(pj.omega);
    out.dtau.push_back(std::move(Jtau));
    out.domega.push_back(std::move(Jomega));
  }
  return out;
}

}  // namespace springtune::internal
