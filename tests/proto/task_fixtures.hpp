// Task documents shared by the proto tests: the contract's example verbatim, and variants of it
// with a samples trajectory, with a PEA, and with optimised trajectories (the paper's Table III
// in joint and in Cartesian space, a three-link arm, a single joint).
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

namespace springtune::proto::testing {

// contract.md "Task document", character for character.
inline const char* const kContractExample = R"json({
  "robot": {
    "plane": "horizontal",
    "links": [
      {"length": 0.10, "mass": 0.2, "com": 0.05, "inertia": 1.7e-4, "damping": 0.01},
      {"length": 0.10, "mass": 0.2, "com": 0.05, "inertia": 1.7e-4, "damping": 0.01}
    ]
  },
  "actuator": {
    "type": "sea",
    "joints": [
      {"motor_inertia": 0.01, "stiffness": {"min": 0.05, "max": 0.82},
       "motor": {"resistance": 3.69, "torque_constant": 0.0184, "gear_ratio": 186, "recovery": 0.0}},
      {"motor_inertia": 0.01, "stiffness": {"min": 0.05, "max": 0.82},
       "motor": {"resistance": 3.69, "torque_constant": 0.0184, "gear_ratio": 186, "recovery": 0.0}}
    ]
  },
  "index": "J2",
  "trajectory": {"fourier": {"period": 1.3963, "joints": [
      {"offset": 1.5, "cos": [0.45], "sin": [0.0]},
      {"offset": 0.1, "cos": [1.5],  "sin": [0.0]}]}},
  "output": {"samples": 256}
})json";

inline nlohmann::json ContractTask() { return nlohmann::json::parse(kContractExample); }

inline constexpr double kPi = 3.14159265358979323846;

// q_j(t_k) = B_j + A_j cos(2π k / N) on N uniform samples.
inline nlohmann::json SampledRow(double offset, double amplitude, int n) {
  nlohmann::json row = nlohmann::json::array();
  for (int k = 0; k < n; ++k) {
    row.push_back(offset + amplitude * std::cos(2.0 * kPi * k / n));
  }
  return row;
}

inline nlohmann::json SamplesTask(int n = 8) {
  nlohmann::json task = ContractTask();
  task["trajectory"] = {
      {"samples",
       {{"period", 1.3963}, {"q", {SampledRow(1.5, 0.45, n), SampledRow(0.1, 1.5, n)}}}}};
  return task;
}

inline nlohmann::json PeaTask() {
  nlohmann::json task = ContractTask();
  task["actuator"]["type"] = "pea";
  for (auto& joint : task["actuator"]["joints"]) {
    joint["stiffness"] = {{"min", 0.0}, {"max", 2.0}};
    joint["preload"] = {{"min", -3.2}, {"max", 3.2}};
  }
  return task;
}

// The paper's Table III: T = 2π, q(0) = (1.4, −1.7), q(T/2) = (1.6, 1.7), at rest.
inline nlohmann::json OptimizeTask() {
  nlohmann::json task = ContractTask();
  task["trajectory"] = nlohmann::json::parse(R"json({"optimize": {
      "period": 6.283185307179586,
      "waypoints": [{"time": 0, "q": [1.4, -1.7], "rest": true},
                    {"time": 3.141592653589793, "q": [1.6, 1.7], "rest": true}]}})json");
  return task;
}

// The same waypoints as end-effector points of the contract's 0.1 m links, elbow up.
inline nlohmann::json CartesianTask() {
  nlohmann::json task = OptimizeTask();
  task["trajectory"]["optimize"]["waypoints"] = nlohmann::json::parse(R"json([
      {"time": 0, "point": [0.1125, 0.069], "elbow": "up", "rest": true},
      {"time": 3.141592653589793, "point": [-0.1017, 0.0842], "elbow": "up", "rest": true}])json");
  return task;
}

// Three links; its point waypoints have no elbow (they are constraints of the optimisation).
inline nlohmann::json ThreeLinkTask() {
  nlohmann::json task = ContractTask();
  task["robot"]["plane"] = "vertical";
  task["robot"]["links"].push_back(task["robot"]["links"][0]);
  task["actuator"]["joints"].push_back(task["actuator"]["joints"][0]);
  task["trajectory"] = nlohmann::json::parse(R"json({"optimize": {
      "period": 2,
      "waypoints": [{"time": 0, "point": [0.2, 0.1], "rest": true},
                    {"time": 1, "point": [0.05, 0.25], "rest": true}],
      "joint_limits": [{"min": -3, "max": 3}, {"min": -3, "max": 3}, {"min": -3, "max": 3}]}})json");
  return task;
}

// A single joint: waypoints in q only.
inline nlohmann::json OneLinkTask() {
  nlohmann::json task = ContractTask();
  task["robot"]["links"].erase(1);
  task["actuator"]["joints"].erase(1);
  task["trajectory"] = nlohmann::json::parse(R"json({"optimize": {
      "period": 1.5,
      "waypoints": [{"time": 0, "q": [0.5], "rest": true}, {"time": 0.75, "q": [-0.5]}]}})json");
  return task;
}

}  // namespace springtune::proto::testing
