// Fixtures of the driver SDK's tests: a scriptable Arm that records what the SDK asked of it,
// dispatches that pass the protocol's parser (and so the SDK's), and a DriverClient running on
// its own thread with its events recorded. Header-only; shared by the sdk_*_test.cpp files.
#pragma once

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <future>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_client.hpp"
#include "springtune/drivers/telemetry_batcher.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers::testing {

namespace driver = proto::driver;

// A 2-joint SEA arm, K = 10 N·m/rad on both joints, ±3 rad, 20 N·m, 50 rad/s, 10 % tolerance.
inline driver::Hello TestHello(int joints = 2, double stiffness = 10.0) {
  driver::Hello hello;
  hello.joints = joints;
  hello.actuator = "sea";
  driver::InstalledSpring spring;
  spring.stiffness = stiffness;
  hello.springs.assign(static_cast<std::size_t>(joints), spring);
  driver::JointLimits limits;
  limits.position_min = -3.0;
  limits.position_max = 3.0;
  limits.torque = 20.0;
  limits.speed = 50.0;
  hello.limits.assign(static_cast<std::size_t>(joints), limits);
  hello.spring_tolerance = 0.1;
  hello.software = "sdk-test-arm";
  return hello;
}

// One period of a sine reference, N samples over `period`, for `joints` joints that want
// springs of `stiffness`.
inline driver::Dispatch TestDispatch(const std::string& execution, int joints = 2,
                                     double stiffness = 10.0, int samples = 16,
                                     double period = 1.0) {
  driver::Dispatch d;
  d.execution = execution;
  d.job = "job-1";
  d.cycles = 2;
  d.period = period;
  d.rate_hz = samples / period;
  d.actuator = "sea";
  const double pi = std::acos(-1.0);
  for (int j = 0; j < joints; ++j) {
    std::vector<double> theta, q, tau;
    for (int i = 0; i < samples; ++i) {
      const double phase = 2.0 * pi * i / samples;
      q.push_back(0.5 * std::sin(phase));
      theta.push_back(0.55 * std::sin(phase));
      tau.push_back(2.0 * std::cos(phase));
    }
    d.theta.push_back(theta);
    d.q.push_back(q);
    d.tau.push_back(tau);
    driver::InstalledSpring spring;
    spring.stiffness = stiffness;
    d.springs.push_back(spring);
    d.motor_inertia.push_back(1e-4);
  }
  d.predicted = {{"J1", 1.5}, {"J2", 2.5}, {"JT", nullptr}};
  nlohmann::json links = nlohmann::json::array();
  for (int j = 0; j < joints; ++j) {
    links.push_back(
        {{"length", 0.3}, {"mass", 1.0}, {"com", 0.15}, {"inertia", 0.01}, {"damping", 0.0}});
  }
  d.robot = {{"plane", "horizontal"}, {"links", links}};
  d.motors = nlohmann::json::array();
  for (int j = 0; j < joints; ++j) d.motors.push_back(nullptr);
  return d;
}

// An arm whose description, springs and run are the test's to set, and which records calls.
class TestArm : public Arm {
 public:
  explicit TestArm(driver::Hello hello = TestHello()) : hello_(std::move(hello)) {}

  driver::Hello Describe() override {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++describes_;
    return hello_;
  }

  bool SetSprings(const std::vector<driver::InstalledSpring>& springs) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++set_springs_calls_;
    last_set_ = springs;
    if (!can_set_springs) return false;
    hello_.springs = springs;
    return true;
  }

  ExecutionReport Run(const driver::Dispatch& dispatch, TelemetrySink& sink,
                      const std::atomic<bool>& stop) override {
    ++runs;
    const auto joints = static_cast<int>(dispatch.theta.size());
    TelemetryBatcher batcher(sink, joints, batch_samples);
    double t = 0.0;
    for (int b = 0; hold_until_stop || b < batches; ++b) {
      if (stop) {
        saw_stop = true;
        return ExecutionReport::Failed("stopped by the SDK");
      }
      for (int s = 0; s < batch_samples; ++s) {
        std::vector<double> values(static_cast<std::size_t>(joints), 0.1);
        batcher.Add(t, values, values, values);
        t += 0.001;
      }
      std::this_thread::sleep_for(batch_interval);
    }
    batcher.Flush();
    driver::Report report;
    report.cycles = dispatch.cycles;
    report.measured = {{"J1", 1.6}, {"J2", 2.4}, {"JT", nullptr}};
    report.i_rms.assign(static_cast<std::size_t>(joints), 0.5);
    report.tracking_error.assign(static_cast<std::size_t>(joints), 0.01);
    return ExecutionReport::Completed(report);
  }

  void SetAdjustable(bool adjustable) {
    const std::lock_guard<std::mutex> lock(mutex_);
    hello_.adjustable_springs = adjustable;
  }
  int set_springs_calls() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return set_springs_calls_;
  }
  std::vector<driver::InstalledSpring> last_set() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return last_set_;
  }

  // The run: `batches` batches of `batch_samples`, `batch_interval` apart, or until stopped.
  int batches = 4;
  int batch_samples = 10;
  std::chrono::milliseconds batch_interval{40};
  std::atomic<bool> hold_until_stop{false};
  bool can_set_springs = true;
  std::atomic<int> runs{0};
  std::atomic<bool> saw_stop{false};

 private:
  mutable std::mutex mutex_;
  driver::Hello hello_;
  int describes_ = 0;
  int set_springs_calls_ = 0;
  std::vector<driver::InstalledSpring> last_set_;
};

// A DriverClient running on its own thread, its events recorded; stopped when it goes.
class RunningClient {
 public:
  RunningClient(DriverOptions options, Arm& arm) {
    options.on_event = [this](const DriverEvent& event) {
      {
        const std::lock_guard<std::mutex> lock(mutex_);
        events_.push_back(event);
      }
      changed_.notify_all();
    };
    client_ = std::make_unique<DriverClient>(std::move(options), arm);
    result_ = std::async(std::launch::async, [this] { return client_->Run(); });
  }
  ~RunningClient() {
    client_->Stop();
    if (result_.valid()) result_.wait();
    // A failed test shows what the driver said, in order.
    if (::testing::Test::HasFailure()) {
      const std::lock_guard<std::mutex> lock(mutex_);
      for (const DriverEvent& event : events_) {
        std::cerr << "  driver event " << ToString(event.kind) << ": " << event.message << '\n';
      }
    }
  }
  RunningClient(const RunningClient&) = delete;
  RunningClient& operator=(const RunningClient&) = delete;

  DriverClient& client() { return *client_; }

  // Run's result within `timeout`, else nothing.
  std::optional<RunResult> Wait(std::chrono::milliseconds timeout) {
    if (!taken_) {
      if (result_.wait_for(timeout) != std::future_status::ready) return std::nullopt;
      taken_ = true;
      value_ = result_.get();
    }
    return value_;
  }

  std::optional<DriverEvent> WaitForEvent(DriverEventKind kind, std::chrono::milliseconds timeout,
                                          int nth = 1) {
    std::unique_lock<std::mutex> lock(mutex_);
    std::optional<DriverEvent> found;
    changed_.wait_for(lock, timeout, [&] {
      int seen = 0;
      for (const DriverEvent& event : events_) {
        if (event.kind == kind && ++seen == nth) {
          found = event;
          return true;
        }
      }
      return false;
    });
    return found;
  }

  int CountEvents(DriverEventKind kind) {
    const std::lock_guard<std::mutex> lock(mutex_);
    int count = 0;
    for (const DriverEvent& event : events_) count += event.kind == kind ? 1 : 0;
    return count;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<DriverEvent> events_;
  std::unique_ptr<DriverClient> client_;
  std::future<RunResult> result_;
  bool taken_ = false;
  RunResult value_;
};

}  // namespace springtune::drivers::testing
