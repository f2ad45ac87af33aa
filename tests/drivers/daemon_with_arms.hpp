// The fixture of the end-to-end tests that run the real springtuned with simulated arms
// (driver_e2e_test.cpp, lab_loop_e2e_test.cpp, cli_dispatch_test.cpp): the daemon in a
// temporary folder, the arms a test starts against it, every log on stderr when a test fails,
// and the folder removed afterwards.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "daemon_process.hpp"
#include "sim_arm_process.hpp"

namespace springtune::testing {

// The path of an example task file.
inline std::string ExamplePath(const std::string& name) {
  return std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name;
}

class DaemonWithArmsTest : public ::testing::Test {
 protected:
  // tag names the temporary folder; the daemon is started by the test (or its SetUp).
  explicit DaemonWithArmsTest(std::string tag) : tag_(std::move(tag)) {}

  void SetUp() override {
    data_ = MakeTempDir(tag_);
    daemon_ = std::make_unique<DaemonProcess>(data_);
  }
  void TearDown() override {
    if (HasFailure()) {
      std::cerr << "--- springtuned ---\n" << daemon_->Log();
      for (const auto& arm : arms_) std::cerr << "--- sim arm ---\n" << arm->Log();
    }
    arms_.clear();
    daemon_.reset();
    std::filesystem::remove_all(data_);
  }
  // A sim arm `name` with the arm of task file `arm_file` against the daemon, its log in the
  // folder.
  SimArmProcess& StartSimArm(const std::string& name, const std::string& arm_file,
                             const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args = {"--server", url_, "--name", name, "--arm", arm_file};
    args.insert(args.end(), extra.begin(), extra.end());
    arms_.push_back(std::make_unique<SimArmProcess>(
        data_ + "/arm-" + std::to_string(arms_.size()) + ".log", args));
    return *arms_.back();
  }

  std::string data_, url_;
  std::unique_ptr<DaemonProcess> daemon_;
  std::vector<std::unique_ptr<SimArmProcess>> arms_;

 private:
  std::string tag_;
};

}  // namespace springtune::testing
