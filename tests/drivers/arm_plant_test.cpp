// The plant's forward dynamics against the core's inverse dynamics: at random states, the q̈
// that PlantDerivative returns, put back into InverseDynamics, gives the link torque of the
// actuator (SEA: K (θ − q); PEA: τ + K (q_e − q) − Jm q̈; minus the smoothed friction), and the
// rotor obeys Jm θ̈ = τ − K (θ − q). This is physics.md §1–2 in the direction the simulation
// needs it, checked to rounding.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "sim_arm_fixtures.hpp"
#include "springtune/core/dynamics.hpp"
#include "springtune/drivers/arm_plant.hpp"

namespace springtune::drivers {
namespace {

Eigen::VectorXd Random(int n, std::mt19937_64& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v(i) = u(rng);
  return v;
}

// f(q, q̇, q̈) of the core for the plant's arm.
Eigen::VectorXd Load(const ArmPlant& plant, const Eigen::VectorXd& x, const Eigen::VectorXd& dx) {
  const int n = plant.dof();
  DynamicsData<double> data(plant.robot);
  Eigen::VectorXd f(n);
  InverseDynamics(plant.robot, data, x.data(), x.data() + n, dx.data() + n, f.data());
  return f;
}

TEST(ArmPlant, SeaForwardDynamicsInvertTheCoreInverseDynamics) {
  const proto::Task task = fixtures::LoadTask("table2_sea_j1.json");
  const SimArmModel model = MakeSimArmModel(task.robot, task.actuation, {{0.2, 0.0}, {0.1, 0.0}});
  const std::vector<double> coulomb = {0.01, 0.002};
  const ArmPlant plant = MakeArmPlant(model, 0.0, coulomb, 0.05);
  ASSERT_EQ(plant.motors, 2);
  ASSERT_EQ(plant.state_size(), 8);
  PlantData data(plant);
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd x = Random(8, rng, 3.0);
    const Eigen::VectorXd tau = Random(2, rng, 0.5);
    Eigen::VectorXd dx;
    ASSERT_TRUE(PlantDerivative(plant, data, x, tau, &dx));
    const Eigen::VectorXd f = Load(plant, x, dx);
    for (int j = 0; j < 2; ++j) {
      const double spring = model.joints[j].spring.stiffness * (x(4 + j) - x(j));
      const double friction = coulomb[j] * std::tanh(x(2 + j) / 0.05);
      EXPECT_NEAR(f(j), spring - friction, 1e-12) << "joint " << j;
      EXPECT_DOUBLE_EQ(dx(4 + j), x(6 + j));
      EXPECT_NEAR(model.joints[j].motor_inertia * dx(6 + j), tau(j) - spring, 1e-12);
    }
    EXPECT_EQ(dx.segment(0, 2), x.segment(2, 2));
  }
}

TEST(ArmPlant, PeaMotorDrivesTheLinkWithItsInertiaAdded) {
  const proto::Task task = fixtures::LoadTask("pea_vertical.json");
  const SimArmModel model = MakeSimArmModel(task.robot, task.actuation, {{0.4, 1.5}, {0.1, 0.3}});
  const ArmPlant plant = MakeArmPlant(model, 0.0, {}, 0.05);
  ASSERT_EQ(plant.motors, 0);
  ASSERT_EQ(plant.state_size(), 4);
  PlantData data(plant);
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd x = Random(4, rng, 3.0);
    const Eigen::VectorXd tau = Random(2, rng, 0.5);
    Eigen::VectorXd dx;
    ASSERT_TRUE(PlantDerivative(plant, data, x, tau, &dx));
    const Eigen::VectorXd f = Load(plant, x, dx);  // gravity included: the plane is vertical
    for (int j = 0; j < 2; ++j) {
      const SpringSetting& s = model.joints[j].spring;
      const double link =
          tau(j) - s.stiffness * (x(j) - s.preload) - model.joints[j].motor_inertia * dx(2 + j);
      EXPECT_NEAR(f(j), link, 1e-12) << "joint " << j;
      EXPECT_DOUBLE_EQ(MotorAngle(plant, x, j), x(j));
      EXPECT_DOUBLE_EQ(MotorSpeed(plant, x, j), x(2 + j));
    }
  }
}

TEST(ArmPlant, InstalledSpringsCarryTheStiffnessErrorAndRigidJointsAreDirect) {
  const proto::Task task = fixtures::LoadTask("table2_sea_j1.json");
  const SimArmModel model =
      MakeSimArmModel(task.robot, task.actuation, {{0.2, 0.0}, {kInfinity, 0.0}});
  const ArmPlant plant = MakeArmPlant(model, -0.2, {}, 0.05);
  EXPECT_DOUBLE_EQ(plant.stiffness[0], 0.8 * 0.2);
  EXPECT_EQ(plant.motor_slot[0], 0);
  EXPECT_EQ(plant.motor_slot[1], -1);  // K = +∞: the motor drives the link
  EXPECT_EQ(plant.stiffness[1], 0.0);
  EXPECT_EQ(plant.state_size(), 6);
  // The rigid joint's motor inertia adds to the link's: τ = (M22 + Jm) q̈2 + ... at rest.
  PlantData data(plant);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  Eigen::VectorXd dx;
  ASSERT_TRUE(PlantDerivative(plant, data, x, Eigen::Vector2d(0.0, 0.01), &dx));
  const Eigen::VectorXd f = Load(plant, x, dx);
  EXPECT_NEAR(f(1) + model.joints[1].motor_inertia * dx(3), 0.01, 1e-14);
  EXPECT_THROW(MakeArmPlant(model, -1.0, {}, 0.05), std::invalid_argument);
  EXPECT_THROW(MakeArmPlant(model, 0.0, {0.1}, 0.05), std::invalid_argument);
}

}  // namespace
}  // namespace springtune::drivers
