// A lab's own arm driver built against the installed springtune::driver_sdk: a one-joint arm,
// its options validated, a dispatch for two joints refused by the SDK's generic check, and a
// DriverClient stopped before it runs, so that Run() describes the arm, checks its hello with
// the protocol's parser and builds its session, then returns without connecting. The install
// test checks the line it prints.
#include <atomic>
#include <cstdio>
#include <string>

#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_client.hpp"

namespace drivers = springtune::drivers;
namespace driver = springtune::proto::driver;

class OneJointArm : public drivers::Arm {
 public:
  driver::Hello Describe() override {
    driver::Hello hello;
    hello.joints = 1;
    hello.actuator = "sea";
    driver::InstalledSpring spring;
    spring.stiffness = 20.0;
    hello.springs = {spring};
    hello.software = "springtune install consumer";
    return hello;
  }
  drivers::ExecutionReport Run(const driver::Dispatch&, drivers::TelemetrySink&,
                               const std::atomic<bool>&) override {
    return drivers::ExecutionReport::Failed("this arm does not move");
  }
};

int main() {
  OneJointArm arm;
  drivers::DriverOptions options;
  options.server = "http://127.0.0.1:9";
  options.name = "install-consumer";
  options.token = "unused";
  if (const std::string error = options.Validate(); !error.empty()) {
    std::fprintf(stderr, "DriverOptions: %s\n", error.c_str());
    return 1;
  }
  drivers::DriverOptions unnamed = options;
  unnamed.name = "no spaces";
  const std::string name_error = unnamed.Validate();

  driver::Dispatch two_joints;
  two_joints.actuator = "sea";
  two_joints.theta = {{0.0}, {0.0}};
  const drivers::CheckOutcome check = drivers::CheckJoints(arm.Describe(), two_joints);

  drivers::DriverClient client(options, arm);
  client.Stop();
  const drivers::RunResult run = client.Run();
  std::printf("driver %s: bad name refused: %s; two joints: %s; run after stop: %s\n",
              options.name.c_str(), name_error.empty() ? "no" : "yes",
              check.accepted ? "accepted" : check.code.c_str(),
              run.ok() ? "ok" : run.message.c_str());
  return run.ok() ? 0 : 1;
}
