// One WebSocket connection of a driver to springtuned, from the TCP connect to the close
// (driver_client.hpp lists the steps; DriverClient loops over sessions with the back-off).
// The session moves bytes, runs the timers and the execution thread; what to send and when is
// DriverProtocolState's (driver_protocol_state.hpp). The Beast implementation lives in
// driver_session.cpp only, so that neither the public headers nor driver_client.cpp compile
// Beast. Private to the SDK.
#pragma once

#include <memory>
#include <string>

#include "driver_protocol_state.hpp"
#include "event_log.hpp"
#include "server_url.hpp"
#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_client.hpp"
#include "springtune/drivers/driver_options.hpp"

namespace springtune::drivers::detail {

class DriverSession {
 public:
  virtual ~DriverSession() = default;

  // Connects, sends `hello_text` (a checked hello), runs the protocol until the connection
  // ends, then stops the arm's execution if one runs and waits for it. Never throws.
  virtual SessionEnd Run() = 0;
  // Thread-safe, also before Run or after it returned: end the session promptly (a running
  // execution gets `failed`, the connection a normal close).
  virtual void Stop() = 0;

  static std::shared_ptr<DriverSession> Create(const DriverOptions& options, ServerUrl url,
                                               std::string hello_text, Arm& arm, EventLog& log);
};

}  // namespace springtune::drivers::detail
