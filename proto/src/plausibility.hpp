// Plausibility warnings (issue 15): what a lab gets wrong without an error — angles in degrees,
// lengths in millimetres, masses in grams, springs whose best value is the end of the range
// the task allowed, a trajectory outside the URDF's joint limits. Nothing here refuses a task:
// each finding is one line of the result's `warnings`, counting joints and waypoints from 1.
#pragma once

#include <string>
#include <vector>

#include "springtune/core/stiffness_solver.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto::detail {

// Thresholds: beyond them a value is more likely a unit slip than a lab's robot.
inline constexpr double kMaxPlausibleAngle = 2.0 * 3.14159265358979323846;  // rad
inline constexpr double kMaxPlausibleLength = 5.0;                          // m
inline constexpr double kMaxPlausibleMass = 500.0;                          // kg

// Of the task alone (appended to task.warnings by the parser).
std::vector<std::string> TaskWarnings(const Task& task);

// Of the solution: optimal springs on a finite stiffness bound, the sampled trajectory beyond
// a joint's URDF limits.
std::vector<std::string> SolutionWarnings(const Task& task,
                                          const springtune::StiffnessSolution& solution,
                                          const springtune::TrajectorySamples& samples);

}  // namespace springtune::proto::detail
