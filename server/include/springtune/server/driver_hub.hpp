// The registry of connected arm drivers (issue 5, proto/DRIVERS.md). A driver's WebSocket
// session registers it with its hello; the hub then owns what the daemon knows of it — its
// description, state, last heartbeat and running execution — and turns its messages into
// execution records in the store. A dispatch of a succeeded job becomes an execution and a
// `dispatch` message; a driver that disconnects or misses three heartbeats mid-run leaves its
// execution `aborted`. No sockets here: the session is behind DriverLink, so the hub is tested
// with a fake link.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/server/job_store.hpp"

namespace springtune::server {

// One driver's connection, implemented by the WebSocket session. Both calls are thread-safe and
// return at once (the session does the I/O on its own strand).
class DriverLink {
 public:
  virtual ~DriverLink() = default;
  virtual void Send(std::string text) = 0;
  virtual void Close(const std::string& reason) = 0;
};

struct DriverHubOptions {
  double heartbeat_s = 2.0;                     // asked of every driver in the welcome
  int missed_heartbeats = 3;                    // silence of this many intervals drops a driver
  std::int64_t max_telemetry_samples = 200000;  // stored per execution; later batches dropped
  // Called after an execution of `job` was created or changed state in the store: the job's
  // document lists its executions (the router's cache drops it). May be empty.
  std::function<void(const std::string& job)> executions_changed;
};

// What became of a dispatch: the domain's answer; the router gives it its HTTP status
// (error_status.hpp).
enum class DispatchResult {
  kDispatched,       // sent to the driver
  kInvalidSprings,   // springs the job cannot have (another joint count, no catalogue)
  kNotDispatchable,  // the job's documents make no dispatch
  kUnknownDriver,    // no driver of that name is connected
  kModelDiffers,     // the arm announced a robot other than the job's
  kBusy,             // the driver is running another execution
};

struct DispatchOutcome {
  DispatchResult result = DispatchResult::kDispatched;
  std::string execution;  // kDispatched: the new execution
  std::string message;    // otherwise: why not (names the job, the driver, the fields)
  // kInvalidSprings: the springs reader's error (its code, its path under /springs).
  std::optional<proto::Error> springs_error;
};

class DriverHub {
 public:
  DriverHub(JobStore& store, DriverHubOptions options);
  ~DriverHub();
  DriverHub(const DriverHub&) = delete;
  DriverHub& operator=(const DriverHub&) = delete;

  // A hello arrived. Nothing: registered, send Welcome(). Else the rejection to send before
  // closing (a driver of that name is connected already).
  std::optional<proto::driver::Rejected> Register(const proto::driver::Hello& hello,
                                                  std::shared_ptr<DriverLink> link);
  proto::driver::Welcome Welcome() const;
  // A message of a registered driver.
  void OnMessage(const std::string& name, const proto::driver::DriverMessage& message);
  // The connection of `name` ended (only if `link` is still its connection).
  void Unregister(const std::string& name, const DriverLink* link, const std::string& why);

  // The job's reference for `springs` (the optimal ones by default) sent to `driver`, or why
  // not (DispatchResult; for kModelDiffers the message names the differing fields).
  DispatchOutcome Dispatch(const JobRecord& job, const std::string& driver, int cycles,
                           const proto::driver::SpringChoice& springs = {});
  // Asks the driver running `execution` to stop; false when no driver is running it.
  bool Abort(const std::string& execution, const std::string& reason);

  // GET /v1/drivers: [{"name", "joints", "actuator", "state", "springs", ...}]; an adjustable
  // arm's springs are those the last accepted dispatch set.
  nlohmann::json List() const;
  std::size_t size() const;

 private:
  struct Driver {
    proto::driver::Hello hello;  // springs: as set by the last accepted dispatch, if adjustable
    std::string spring_set;      // of the last accepted dispatch
    std::shared_ptr<DriverLink> link;
    std::string state = "idle";  // idle | running
    std::string execution;       // dispatched or running
    std::string job;             // of that execution
    std::chrono::steady_clock::time_point last_seen;
    std::int64_t connected_ms = 0;
    int executions = 0;
  };
  void Watchdog();
  void ExecutionsChanged(const std::string& job) const;
  // What the hub keeps of a dispatched execution until it ends.
  struct Pending {
    nlohmann::json record;  // {"springs": {...}, "predicted": {...}}: stored with every update
    std::vector<proto::driver::InstalledSpring> springs;
    std::string spring_set;
  };
  // Ends the driver's execution; `report` (the driver's figures, or null) is merged into the
  // pending record before it is stored.
  void EndExecution(Driver& driver, ExecutionState state, const std::string& reason,
                    const nlohmann::json& report);

  JobStore& store_;
  DriverHubOptions options_;
  mutable std::mutex mutex_;
  std::map<std::string, Driver> drivers_;
  std::map<std::string, Pending> pending_;  // by execution
  bool stopping_ = false;
  std::condition_variable stop_;
  std::thread watchdog_;
};

}  // namespace springtune::server
