// The generic dispatch checks (dispatch_check.hpp).
#include "springtune/drivers/dispatch_check.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <utility>

#include "springtune/proto/model_check.hpp"

namespace springtune::drivers {
namespace {

using proto::driver::Dispatch;
using proto::driver::Hello;
using proto::driver::InstalledSpring;

double Slack(double bound, const CheckTolerances& tolerances) {
  return std::abs(bound) * tolerances.limits_relative + 1e-12;
}

std::string Percent(double fraction) {
  std::ostringstream out;
  out.precision(3);
  out << fraction * 100.0 << " %";
  return out.str();
}

std::string Describe(const InstalledSpring& spring) {
  if (spring.rigid) return "rigid";
  std::ostringstream out;
  out << "K = " << spring.stiffness << " N·m/rad";
  return out.str();
}

// One sample array against [low, high]; the first sample outside, as a refusal.
CheckOutcome CheckRange(const std::vector<double>& samples, double low, double high, double rate_hz,
                        const std::string& what, const char* unit,
                        const CheckTolerances& tolerances) {
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double value = samples[i];
    const bool below = value < low - Slack(low, tolerances);
    const bool above = value > high + Slack(high, tolerances);
    if (!below && !above) continue;
    std::ostringstream out;
    out << what << " reaches " << value << " " << unit << " at sample " << i + 1;
    if (rate_hz > 0.0) out << " (t = " << static_cast<double>(i) / rate_hz << " s)";
    out << ", " << (below ? "below its limit " : "above its limit ") << (below ? low : high) << " "
        << unit;
    return CheckOutcome::Refuse(kRefusedLimits, out.str());
  }
  return CheckOutcome::Accept();
}

}  // namespace

CheckOutcome CheckOutcome::Accept(std::vector<double> stiffness_mismatch) {
  CheckOutcome outcome;
  outcome.accepted = true;
  outcome.stiffness_mismatch = std::move(stiffness_mismatch);
  return outcome;
}

CheckOutcome CheckOutcome::Refuse(std::string code, std::string reason) {
  CheckOutcome outcome;
  outcome.code = std::move(code);
  outcome.reason = std::move(reason);
  return outcome;
}

double StiffnessMismatch(const InstalledSpring& installed, const InstalledSpring& wanted) {
  if (installed.rigid || wanted.rigid) {
    return installed.rigid == wanted.rigid ? 0.0 : std::numeric_limits<double>::infinity();
  }
  if (wanted.stiffness == 0.0) {
    return installed.stiffness == 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  }
  return std::abs(installed.stiffness / wanted.stiffness - 1.0);
}

CheckOutcome CheckJoints(const Hello& arm, const Dispatch& dispatch) {
  const auto joints = static_cast<std::size_t>(arm.joints);
  const auto mismatch = [&](const char* what, std::size_t count) {
    std::ostringstream out;
    out << "the dispatch has " << count << " joints (" << what << "), the arm has " << arm.joints;
    return CheckOutcome::Refuse(kRefusedJointCount, out.str());
  };
  if (dispatch.theta.size() != joints) return mismatch("theta", dispatch.theta.size());
  if (!dispatch.q.empty() && dispatch.q.size() != joints) return mismatch("q", dispatch.q.size());
  if (!dispatch.tau.empty() && dispatch.tau.size() != joints) {
    return mismatch("tau", dispatch.tau.size());
  }
  if (dispatch.springs.size() != joints) return mismatch("springs", dispatch.springs.size());
  if (dispatch.actuator != arm.actuator) {
    // An SEA optimum on a PEA arm (or the reverse) is a question of where the springs are.
    return CheckOutcome::Refuse(kRefusedSprings, "the dispatch was optimised for actuator \"" +
                                                     dispatch.actuator + "\", the arm is \"" +
                                                     arm.actuator + "\"");
  }
  return CheckOutcome::Accept();
}

CheckOutcome CheckModel(const Hello& arm, const Dispatch& dispatch) {
  if (arm.model.is_null()) return CheckOutcome::Accept();
  const std::vector<std::string> differences = proto::ModelDifferences(
      arm.model, dispatch.robot, dispatch.motor_inertia, dispatch.motors, arm.model_tolerance);
  if (differences.empty()) return CheckOutcome::Accept();
  return CheckOutcome::Refuse(kRefusedModel,
                              proto::DescribeModelDifferences(differences, arm.model_tolerance));
}

CheckOutcome CheckLimits(const Hello& arm, const Dispatch& dispatch,
                         const CheckTolerances& tolerances) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < arm.limits.size(); ++j) {
    const proto::driver::JointLimits& limits = arm.limits[j];
    const std::string joint = "joint " + std::to_string(j + 1);

    // The link's position: q_d where the dispatch has it, else θ_d (equal for a PEA).
    const std::vector<std::vector<double>>& position =
        dispatch.q.empty() ? dispatch.theta : dispatch.q;
    if ((limits.position_min || limits.position_max) && j < position.size()) {
      CheckOutcome outcome = CheckRange(position[j], limits.position_min.value_or(-kInf),
                                        limits.position_max.value_or(kInf), dispatch.rate_hz,
                                        joint + "'s position reference", "rad", tolerances);
      if (!outcome.accepted) return outcome;
    }
    if (limits.torque && j < dispatch.tau.size()) {
      CheckOutcome outcome = CheckRange(dispatch.tau[j], -*limits.torque, *limits.torque,
                                        dispatch.rate_hz, joint + "'s torque", "N·m", tolerances);
      if (!outcome.accepted) return outcome;
    }
    if (limits.speed && j < dispatch.theta.size() && dispatch.rate_hz > 0.0) {
      const std::vector<double>& theta = dispatch.theta[j];
      std::vector<double> speed(theta.size());
      for (std::size_t i = 0; i < theta.size(); ++i) {
        // Periodic: the reference repeats, so the last sample leads back to the first.
        speed[i] = (theta[(i + 1) % theta.size()] - theta[i]) * dispatch.rate_hz;
      }
      CheckOutcome outcome = CheckRange(speed, -*limits.speed, *limits.speed, dispatch.rate_hz,
                                        joint + "'s motor speed", "rad/s", tolerances);
      if (!outcome.accepted) return outcome;
    }
  }
  return CheckOutcome::Accept();
}

CheckOutcome CheckSprings(const Hello& arm, const Dispatch& dispatch,
                          const CheckTolerances& tolerances) {
  if (arm.springs.size() != dispatch.springs.size()) {
    std::ostringstream out;
    out << "the dispatch has springs for " << dispatch.springs.size() << " joints, the arm has "
        << arm.springs.size();
    return CheckOutcome::Refuse(kRefusedJointCount, out.str());
  }
  std::vector<double> mismatch(arm.springs.size(), 0.0);
  for (std::size_t j = 0; j < arm.springs.size(); ++j) {
    const InstalledSpring& installed = arm.springs[j];
    const InstalledSpring& wanted = dispatch.springs[j];
    mismatch[j] = StiffnessMismatch(installed, wanted);
    if (!(mismatch[j] <= arm.spring_tolerance)) {
      std::ostringstream out;
      out << "joint " << j + 1 << " has " << Describe(installed)
          << " installed, the dispatch wants " << Describe(wanted);
      if (std::isfinite(mismatch[j])) {
        out << " (mismatch " << Percent(mismatch[j]) << " > tolerance "
            << Percent(arm.spring_tolerance) << ")";
      }
      return CheckOutcome::Refuse(kRefusedSprings, out.str());
    }
    if (!installed.rigid && !wanted.rigid) {
      const double preload_gap =
          std::abs(installed.preload.value_or(0.0) - wanted.preload.value_or(0.0));
      if (!(preload_gap <= tolerances.preload)) {
        std::ostringstream out;
        out << "joint " << j + 1 << "'s spring preload is " << installed.preload.value_or(0.0)
            << " rad, the dispatch wants " << wanted.preload.value_or(0.0) << " rad (off by "
            << preload_gap << " rad > " << tolerances.preload << " rad)";
        return CheckOutcome::Refuse(kRefusedSprings, out.str());
      }
    }
  }
  return CheckOutcome::Accept(std::move(mismatch));
}

}  // namespace springtune::drivers
