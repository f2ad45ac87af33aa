// Test fixture shared by the tests of one real springtuned on its own SQLite store
// (daemon_test.cpp, daemon_fault_test.cpp): a data folder per test, the daemon started in it
// (again after a kill: the same store), its log printed when the test fails, and the full disk
// of the fault tests, a file-size limit of 1 byte on the running daemon: every store write then
// fails as on a full disk (SIGXFSZ is ignored by the daemon), and its log stops too.
#pragma once

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "daemon_process.hpp"

namespace springtune::testing {

class DaemonFixture : public ::testing::Test {
 protected:
  void SetUp() override { data_ = MakeTempDir("daemon"); }
  void TearDown() override {
    if (HasFailure() && daemon_) std::cerr << "--- springtuned log ---\n" << daemon_->Log();
    daemon_.reset();
    std::filesystem::remove_all(data_);
  }
  std::string Start(const std::vector<std::string>& args = {}) {
    if (!daemon_) daemon_ = std::make_unique<DaemonProcess>(data_);
    return daemon_->Start(args);
  }
  void FillDisk() {
    const rlimit full{1, RLIM_INFINITY};
    ASSERT_EQ(prlimit(daemon_->pid(), RLIMIT_FSIZE, &full, nullptr), 0);
  }
  void FreeDisk() {
    const rlimit space{RLIM_INFINITY, RLIM_INFINITY};
    ASSERT_EQ(prlimit(daemon_->pid(), RLIMIT_FSIZE, &space, nullptr), 0);
  }

  std::string data_;
  std::unique_ptr<DaemonProcess> daemon_;
};

}  // namespace springtune::testing
