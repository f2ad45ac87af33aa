// A lab's own program using the installed core: the single joint of physics.md §4 at
// resonance, whose optimal J2 stiffness is known in closed form (c = 0: K = Jm ω² M / (Jm + M)).
#include <cstdio>

#include "springtune/core/stiffness_solver.hpp"

int main() {
  springtune::ArmModel arm;
  arm.links = {springtune::Link{0.1, 0.0, 0.0, 0.1, 0.0}};
  springtune::Actuation act;
  springtune::JointActuator joint;
  joint.motor_inertia = 0.1;
  joint.k_min = 1e-3;
  act.joints = {joint};
  springtune::FourierTrajectory t;
  t.period = 3.14159265358979323846;  // ω = 2: K = 0.1 · 4 · 0.1 / 0.2 = 0.2
  t.offset = Eigen::VectorXd::Zero(1);
  t.cos_coeff = Eigen::MatrixXd::Zero(1, 1);
  t.sin_coeff = Eigen::MatrixXd::Constant(1, 1, 0.5);
  const auto sol = springtune::SolveStiffness(arm, act, springtune::CostIndex::kJ2, t);
  std::printf("K = %.6f N m/rad, J2 = %.3g\n", sol.springs[0].stiffness, sol.indices.J2);
  return 0;
}
