// The ids of jobs and executions, for both job stores: 128 random bits as 32 hex digits, ids
// that no two daemons (or restarts) share, so that stores on one database never collide.
#pragma once

#include <cstdio>
#include <random>
#include <string>

namespace springtune::server::detail {

inline std::string NewId() {
  static thread_local std::random_device device;
  std::string id;
  char part[9];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(part, sizeof part, "%08x", static_cast<unsigned>(device()));
    id += part;
  }
  return id;
}

}  // namespace springtune::server::detail
