// What the server's in-process tests register with a DriverHub in place of a connected arm: the
// hello of a two-joint SEA arm (the springs of examples/table2_sea_j1.json's result) and a link
// that drops what it is sent.
#pragma once

#include <optional>
#include <string>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/server/driver_hub.hpp"

namespace springtune::server::test_support {

inline proto::driver::Hello TwoJointHello(const std::string& name = "arm-1") {
  proto::driver::Hello h;
  h.name = name;
  h.joints = 2;
  h.actuator = "sea";
  h.springs = {{0.2, std::nullopt, false}, {0.09, std::nullopt, false}};
  h.software = "test";
  return h;
}

class SilentLink : public DriverLink {
 public:
  void Send(std::string /*text*/) override {}
  void Close(const std::string& /*reason*/) override {}
};

}  // namespace springtune::server::test_support
