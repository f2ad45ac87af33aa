// The connection of one arm to springtuned (issue 5, proto/DRIVERS.md): what a real arm's driver
// program creates with its options and its Arm, then runs until it is stopped. Run():
//
//   1. connects to ws://HOST:PORT/v1/drivers/connect with `Authorization: Bearer TOKEN`
//      (401/403 on the upgrade end Run: a wrong token does not get better by retrying);
//   2. sends the hello (the arm's Describe(), checked with the protocol's own parser first);
//   3. waits for the welcome, or a rejection (duplicate_name, invalid_hello, protocol_version:
//      each ends Run with that code; so does a welcome of another protocol version);
//   4. sends a heartbeat every heartbeat_s of the welcome, saying idle or running;
//   5. takes dispatches one at a time on an execution thread: the arm's CheckDispatch, then
//      accepted + the arm's Run (telemetry batches) + report or failed; or refused. A dispatch
//      while one is in hand is refused "busy"; an abort of the running one stops the arm, and
//      nothing more is sent for it (proto/DRIVERS.md);
//   6. parses every daemon message with ParseDaemonMessage: one that fails is reported as an
//      event and ignored (a dispatch whose execution id can be read is refused "invalid", so
//      the daemon is not left waiting);
//   7. on a dropped connection (or none at all) stops the running execution — the daemon marks
//      it aborted — waits for the arm to return, and reconnects after the back-off of
//      reconnect_backoff.hpp, with a fresh Describe().
//
// Stop(), from any thread (a signal handler's thread, a UI), ends Run promptly: a running
// execution gets `failed` ("the driver is stopping") and the arm its stop flag, the connection
// is closed normally, and Run returns once the arm's Run has returned. Errors are values: Run
// returns RunResult and lets no exception escape.
#pragma once

#include <memory>
#include <string>

#include "springtune/drivers/arm.hpp"
#include "springtune/drivers/driver_options.hpp"

namespace springtune::drivers {

// RunResult codes. The three rejections are the protocol's codes, as the daemon sent them.
inline constexpr const char* kErrorDuplicateName = "duplicate_name";
inline constexpr const char* kErrorInvalidHello = "invalid_hello";  // the daemon's or ours
inline constexpr const char* kErrorProtocolVersion = "protocol_version";
inline constexpr const char* kErrorUnauthorized = "unauthorized";  // 401 on the upgrade
inline constexpr const char* kErrorForbidden = "forbidden";        // 403: not role driver
inline constexpr const char* kErrorInvalidOptions = "invalid_options";
inline constexpr const char* kErrorArm = "arm_error";      // Describe() threw
inline constexpr const char* kErrorInternal = "internal";  // a bug of the SDK, caught

// How Run ended: Stop() (ok) or an error that retrying would not fix.
struct RunResult {
  std::string code;     // empty: stopped; else a kError* code
  std::string message;  // for people: what happened and what to do about it
  bool ok() const { return code.empty(); }
};

class DriverClient {
 public:
  // `arm` must outlive the client.
  DriverClient(DriverOptions options, Arm& arm);
  ~DriverClient();
  DriverClient(const DriverClient&) = delete;
  DriverClient& operator=(const DriverClient&) = delete;

  // Blocks until Stop() or a fatal error (see RunResult). One Run per client: after Stop(),
  // a new Run returns at once.
  RunResult Run();

  // Thread-safe, idempotent, may come before Run.
  void Stop();

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace springtune::drivers
