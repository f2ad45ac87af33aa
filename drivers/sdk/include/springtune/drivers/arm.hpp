// The hooks a real arm implements to be driven by springtuned (issue 5): what the arm is, how
// it checks (or sets) its springs for a dispatch, and how it runs a motor reference while
// reading its sensors. DriverClient (driver_client.hpp) owns the connection and calls these;
// an arm never sees the network. drivers/skeleton/skeleton_driver.cpp is the commented
// starting point, drivers/README.md the walk-through.
//
// Threads: Describe() is called on the thread of DriverClient::Run() once per connection;
// CheckDispatch(), SetSprings() and Run() on the SDK's execution thread, one dispatch at a
// time (a second dispatch while one runs is refused "busy" without calling the arm), so an
// arm needs no locking of its own between them. Every hook may take time (SetSprings may move
// hardware): heartbeats go on meanwhile from the connection's thread. An exception a hook
// throws is caught: from Describe() it ends Run with an error, from CheckDispatch() it refuses
// the dispatch ("invalid"), from Run() it fails the execution with its what().
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "springtune/drivers/dispatch_check.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers {

// Where Arm::Run sends its telemetry. Thread-safe; Push returns at once (the batch is queued
// and written by the connection's thread).
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  // One batch of samples (telemetry.execution is filled in by the SDK). False when it was not
  // sent: the connection is gone, or the batch is malformed (arrays of different lengths, a
  // NaN...; the event log says which). The signal to end the run is Run's `stop`, not this.
  virtual bool Push(proto::driver::Telemetry batch) = 0;
};

// How an execution ended: the report of a completed run, or why it broke off.
struct ExecutionReport {
  bool completed = false;
  // completed: report.execution is filled in by the SDK, and a `measured` left null is sent
  // as {"J1": null, "J2": null, "JT": null} (not computed by this arm).
  proto::driver::Report report;
  std::string failure;  // not completed: the reason, for people

  static ExecutionReport Completed(proto::driver::Report report);
  static ExecutionReport Failed(std::string reason);
};

class Arm {
 public:
  virtual ~Arm() = default;

  // What the arm is, sent as the hello of every connection: joints, actuator ("sea" | "pea"),
  // the springs installed per joint, limits per joint (or none), adjustable_springs, the
  // spring_tolerance it accepts, and `software`. `name` and `protocol` are filled in by the
  // SDK (DriverOptions::name). Called again on each reconnection, so springs set meanwhile
  // are reported as they now are. Should be cheap: the default CheckDispatch calls it too.
  virtual proto::driver::Hello Describe() = 0;

  // Accept or refuse a dispatch before anything moves. The default does the generic checks of
  // dispatch_check.hpp against Describe(): joint count and actuator, the reference within the
  // limits, then the springs — set with SetSprings() when the arm is adjustable (and read back
  // through Describe()), else compared within the tolerance. Override to add the arm's own
  // checks (workspace, temperature, an operator's enable switch), calling this one first.
  virtual CheckOutcome CheckDispatch(const proto::driver::Dispatch& dispatch);

  // Adjustable arms: set the joints' springs to these (one per joint); false when the arm
  // cannot (the dispatch is then refused "springs"). The default (a fixed arm) returns false.
  virtual bool SetSprings(const std::vector<proto::driver::InstalledSpring>& springs);

  // Run an accepted dispatch: stream the motor reference θ_d (dispatch.theta, [joint][sample]
  // at dispatch.rate_hz, repeated dispatch.cycles times; dispatch.tau is the feed-forward),
  // read the sensors, push telemetry through `sink` in batches, and return the report
  // (measured indices, I_RMS, tracking error, waypoint distances) or a failure. `stop` turns
  // true when the daemon aborts, the connection drops or the program stops: bring the arm to
  // a safe halt and return promptly — what is returned then is not sent (the daemon has been
  // told, or has written the execution off).
  virtual ExecutionReport Run(const proto::driver::Dispatch& dispatch, TelemetrySink& sink,
                              const std::atomic<bool>& stop) = 0;
};

}  // namespace springtune::drivers
