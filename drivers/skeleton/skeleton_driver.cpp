// The skeleton of a real arm's driver: copy this file to start one (drivers/README.md). Every
// place where a real arm does something of its own is marked "YOUR ARM:" and says what goes
// there; everything else — the connection to springtuned, the token, heartbeats, reconnects,
// the protocol's checks, one dispatch at a time — is the SDK's (driver_client.hpp).
//
// As it stands it drives no hardware: it describes a 2-joint SEA arm and, when it runs a
// dispatch, "measures" exactly the reference at zero current. That is on purpose, so that the
// program can be run against a daemon to see the protocol work (registration, dispatch,
// telemetry, report) before any of the arm's code is written:
//
//   SPRINGTUNE_TOKEN=... springtune-driver-skeleton --server http://127.0.0.1:8080 --name arm-1
//
// SIGINT or SIGTERM stops it: a running execution is reported failed, the arm is told to stop.
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_client.hpp"
#include "springtune/drivers/telemetry_batcher.hpp"

namespace {

namespace driver = springtune::proto::driver;
using springtune::drivers::Arm;
using springtune::drivers::CheckOutcome;
using springtune::drivers::DriverClient;
using springtune::drivers::DriverEvent;
using springtune::drivers::DriverOptions;
using springtune::drivers::ExecutionReport;
using springtune::drivers::RunResult;
using springtune::drivers::TelemetryBatcher;
using springtune::drivers::TelemetrySink;

constexpr int kJoints = 2;

// What the control loop reads from the arm once per reference sample.
struct SensorReading {
  std::vector<double> q;        // link angles, rad (link encoders)
  std::vector<double> theta;    // motor angles, rad (motor encoders, on the link side)
  std::vector<double> current;  // motor currents, A
};

class SkeletonArm final : public Arm {
 public:
  driver::Hello Describe() override {
    driver::Hello hello;
    // YOUR ARM: the joints and the actuator arrangement: "sea" (spring between motor and
    // link) or "pea" (spring in parallel with the motor).
    hello.joints = kJoints;
    hello.actuator = "sea";
    // YOUR ARM: the springs installed now, one per joint, as measured on the arm (not as
    // ordered): K in N·m/rad; rigid = true for a joint without a spring; a PEA's preload.
    // Read them from the arm's configuration store, or from the springs' identification.
    driver::InstalledSpring spring;
    spring.stiffness = 20.0;
    hello.springs.assign(kJoints, spring);
    // YOUR ARM: the limits the arm must never be asked to exceed, per joint: link position
    // range (rad), link-side torque (N·m), motor speed on the link side (rad/s). The SDK
    // refuses a dispatch whose reference goes beyond them ("limits"). Leave empty for none.
    driver::JointLimits limits;
    limits.position_min = -3.0;
    limits.position_max = 3.0;
    limits.torque = 50.0;
    limits.speed = 20.0;
    hello.limits.assign(kJoints, limits);
    // YOUR ARM: true if the arm can set its springs itself (variable-stiffness actuators, a
    // spring changer); then SetSprings below does it and the tolerance matters less.
    hello.adjustable_springs = false;
    // YOUR ARM: how far the installed stiffness may be from the optimum for a run to be
    // worth it (relative: 0.1 = 10 %). The paper's §VII arm ran within a few percent.
    hello.spring_tolerance = 0.1;
    hello.software = "springtune-driver-skeleton";
    return hello;
  }

  CheckOutcome CheckDispatch(const driver::Dispatch& dispatch) override {
    // The SDK's generic checks first: joint count, actuator, limits, springs.
    CheckOutcome outcome = Arm::CheckDispatch(dispatch);
    if (!outcome.accepted) return outcome;
    // YOUR ARM: the checks only the arm can make before anything moves: is it homed and
    // enabled, is the operator's enable switch on, is the start pose (θ_d at sample 0) close
    // to where the arm stands now, is the workspace clear. Refuse with a reason a person at
    // the daemon can act on, e.g.
    //   return CheckOutcome::Refuse(springtune::drivers::kRefusedInvalid, "arm not homed");
    return outcome;
  }

  bool SetSprings(const std::vector<driver::InstalledSpring>& /*springs*/) override {
    // YOUR ARM (adjustable_springs only): move the stiffness actuators to these springs and
    // wait until they are there; return false if the arm cannot. Describe() must then report
    // the new springs: the SDK reads them back to compute the mismatch it sends.
    return false;
  }

  ExecutionReport Run(const driver::Dispatch& dispatch, TelemetrySink& sink,
                      const std::atomic<bool>& stop) override {
    const auto samples = dispatch.theta.front().size();
    const auto step = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(1.0 / dispatch.rate_hz));
    TelemetryBatcher telemetry(sink, kJoints);
    std::vector<double> square_error(kJoints, 0.0);
    std::vector<double> square_current(kJoints, 0.0);
    long count = 0;

    // YOUR ARM: bring the arm to the start pose θ_d(0) slowly, and enable the controllers.
    const auto start = std::chrono::steady_clock::now();
    auto next = start;
    for (int cycle = 0; cycle < dispatch.cycles; ++cycle) {
      for (std::size_t i = 0; i < samples; ++i) {
        if (stop) {
          // YOUR ARM: stop safely (hold position, or ramp the torque down), then return.
          return ExecutionReport::Failed("stopped");
        }
        std::vector<double> theta_d(kJoints), tau_ff(kJoints);
        for (int j = 0; j < kJoints; ++j) {
          theta_d[j] = dispatch.theta[j][i];
          tau_ff[j] = dispatch.tau[j][i];
        }
        // YOUR ARM: send θ_d (and the feed-forward τ if the controller takes one) to the motor
        // position controllers, for this sample period.
        static_cast<void>(tau_ff);

        // YOUR ARM: read the sensors. The skeleton "measures" the reference itself.
        const SensorReading reading = ReadSensors(dispatch, i);

        const double t =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        telemetry.Add(t, reading.q, reading.theta, reading.current);
        for (int j = 0; j < kJoints; ++j) {
          const double error = reading.q[j] - dispatch.q[j][i];
          square_error[j] += error * error;
          square_current[j] += reading.current[j] * reading.current[j];
        }
        ++count;
        next += step;
        std::this_thread::sleep_until(next);  // YOUR ARM: or the real-time loop's own clock
      }
    }
    telemetry.Flush();

    driver::Report report;
    report.cycles = dispatch.cycles;
    for (int j = 0; j < kJoints; ++j) {
      report.i_rms.push_back(std::sqrt(square_current[j] / static_cast<double>(count)));
      report.tracking_error.push_back(std::sqrt(square_error[j] / static_cast<double>(count)));
    }
    // YOUR ARM: the indices per period at steady state (skip the first cycles), from the
    // measured current and motor speed: J1 = Σ∫(τω)², J2 = Σ∫τ², JT (physics.md §3), with
    // τ = N·K_I·i. Left null they are sent as not computed. Also the end effector's distance
    // from each of dispatch.waypoints at its time, if the arm can measure it.
    return ExecutionReport::Completed(report);
  }

 private:
  static SensorReading ReadSensors(const driver::Dispatch& dispatch, std::size_t sample) {
    SensorReading reading;
    for (int j = 0; j < kJoints; ++j) {
      reading.q.push_back(dispatch.q[j][sample]);
      reading.theta.push_back(dispatch.theta[j][sample]);
      reading.current.push_back(0.0);
    }
    return reading;
  }
};

void Usage() {
  std::fprintf(stderr,
               "usage: springtune-driver-skeleton --server http://HOST:PORT --name NAME\n"
               "       (the token of role driver in SPRINGTUNE_TOKEN)\n");
}

}  // namespace

int main(int argc, char** argv) {
  DriverOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if ((arg == "--server" || arg == "--name") && i + 1 < argc) {
      (arg == "--server" ? options.server : options.name) = argv[++i];
    } else {
      Usage();
      return 2;
    }
  }
  options.on_event = [](const DriverEvent& event) {
    // YOUR ARM: the events could also drive a status light or the arm's HMI.
    std::fprintf(stderr, "%s\n", event.message.c_str());
  };
  if (const std::string error = options.Validate(); !error.empty()) {
    std::fprintf(stderr, "springtune-driver-skeleton: %s\n", error.c_str());
    Usage();
    return 2;
  }

  // Signals go to a thread that waits for them, so that Stop() runs outside a signal handler
  // (it takes locks). Blocked before any thread starts, so that every thread inherits it.
  // SIGUSR1 is this program's own: it wakes the waiting thread when Run ends by itself.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGUSR1);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  SkeletonArm arm;
  DriverClient client(options, arm);
  std::thread stopper([&] {
    int signal = 0;
    sigwait(&signals, &signal);
    if (signal != SIGUSR1) client.Stop();
  });

  const RunResult result = client.Run();
  pthread_kill(stopper.native_handle(), SIGUSR1);
  stopper.join();
  if (!result.ok()) {
    std::fprintf(stderr, "springtune-driver-skeleton: %s (%s)\n", result.message.c_str(),
                 result.code.c_str());
    return 1;
  }
  return 0;
}
