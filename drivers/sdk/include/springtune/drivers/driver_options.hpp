// How a driver reaches springtuned (issue 5): the daemon's URL, the token of role `driver`, the
// name the arm registers under, the reconnect back-off and the timeouts. Options with in-class
// defaults and a Validate() that names the field to blame (style.md, after Ceres' options), so
// that a driver program can print it and exit before it touches the network.
#pragma once

#include <cstddef>
#include <string>

#include "springtune/drivers/driver_event.hpp"
#include "springtune/drivers/reconnect_backoff.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers {

// SPRINGTUNE_TOKEN, or empty when it is not set: the token stays out of command lines (and so
// out of `ps` and shell histories), as for the springtune CLI.
std::string TokenFromEnvironment();

struct DriverOptions {
  // http://HOST:PORT of springtuned; the SDK connects to ws://HOST:PORT/v1/drivers/connect.
  // Plain http only (no TLS here: a remote daemon is reached through a tunnel or a proxy).
  std::string server;
  std::string token = TokenFromEnvironment();  // sent as `Authorization: Bearer TOKEN`
  // The name the arm registers under, [A-Za-z0-9_.-]{1,64}; it replaces the name of the arm's
  // Describe(), so the same arm class can run under several names.
  std::string name;

  BackoffOptions backoff;

  double connect_timeout_s = 10.0;  // TCP connect, then the WebSocket upgrade
  double welcome_timeout_s = 10.0;  // from the hello to the welcome or rejection
  // Nothing heard from the daemon for this long (it is pinged at half of it) ends the
  // connection: a daemon host that vanished without closing the TCP connection is noticed.
  double silence_timeout_s = 15.0;
  // The largest daemon message taken (a dispatch carries every sample of the reference): by
  // default the protocol's own bound on a frame.
  std::size_t max_message_bytes = proto::driver::kMaxFrameBytes;
  // Telemetry waiting to be written beyond this is dropped (and said so), rather than letting
  // a slow link grow the driver's memory without bound; the report is never dropped.
  std::size_t max_queued_telemetry_bytes = std::size_t{16} << 20;

  // Where the events go; empty: one line each on stderr.
  DriverEventCallback on_event;

  // Empty when valid, else what is wrong, naming the field ("server: ...").
  std::string Validate() const;
};

}  // namespace springtune::drivers
