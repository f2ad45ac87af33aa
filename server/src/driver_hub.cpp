// The registry of connected arm drivers (driver_hub.hpp).
#include "springtune/server/driver_hub.hpp"

#include <spdlog/spdlog.h>

#include <utility>

#include "log_text.hpp"
#include "springtune/proto/model_check.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;
namespace driver = proto::driver;

std::int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// The execution a driver message is about ("" for a heartbeat or hello).
std::string Text(const json& document) {
  return document.dump(-1, ' ', false, json::error_handler_t::replace);
}

json SpringsList(const std::vector<driver::InstalledSpring>& springs) {
  json list = json::array();
  for (const auto& s : springs) {
    json one = {{"stiffness", s.rigid ? json() : json(s.stiffness)}, {"rigid", s.rigid}};
    if (s.preload) one["preload"] = *s.preload;
    list.push_back(one);
  }
  return list;
}

std::string ExecutionOf(const driver::DriverMessage& m) {
  return std::visit(
      [](const auto& v) -> std::string {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, driver::Hello> || std::is_same_v<T, driver::Heartbeat>) {
          return "";
        } else {
          return v.execution;
        }
      },
      m);
}

}  // namespace

DriverHub::DriverHub(JobStore& store, DriverHubOptions options)
    : store_(store), options_(std::move(options)), watchdog_([this] { Watchdog(); }) {}

DriverHub::~DriverHub() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  watchdog_.join();
}

driver::Welcome DriverHub::Welcome() const {
  driver::Welcome w;
  w.heartbeat_s = options_.heartbeat_s;
  return w;
}

std::optional<driver::Rejected> DriverHub::Register(const driver::Hello& hello,
                                                    std::shared_ptr<DriverLink> link) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (drivers_.count(hello.name)) {
    spdlog::warn("driver {}: refused, a driver of that name is connected", hello.name);
    return driver::Rejected{"duplicate_name",
                            "a driver named \"" + hello.name + "\" is connected already"};
  }
  Driver d;
  d.hello = hello;
  d.link = std::move(link);
  d.last_seen = std::chrono::steady_clock::now();
  d.connected_ms = NowMs();
  drivers_.emplace(hello.name, std::move(d));
  spdlog::info("driver {} connected: {} joints, {}, \"{}\"", LogText(hello.name), hello.joints,
               hello.actuator, LogText(hello.software));
  return std::nullopt;
}

void DriverHub::ExecutionsChanged(const std::string& job) const {
  if (options_.executions_changed && !job.empty()) options_.executions_changed(job);
}

void DriverHub::EndExecution(Driver& d, ExecutionState state, const std::string& reason,
                             const json& report) {
  if (d.execution.empty()) return;
  json record = report.is_object() ? report : json::object();
  if (const auto it = pending_.find(d.execution); it != pending_.end()) {
    for (const auto& [key, value] : it->second.record.items()) record[key] = value;
  }
  if (store_.UpdateExecution(d.execution, state, reason, Text(record))) {
    spdlog::info("execution {} on {}: {}{}{}", d.execution, d.hello.name, ToString(state),
                 reason.empty() ? "" : ": ", reason);
  }
  ExecutionsChanged(d.job);
  pending_.erase(d.execution);
  d.execution.clear();
  d.job.clear();
  d.state = "idle";
}

void DriverHub::OnMessage(const std::string& name, const driver::DriverMessage& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = drivers_.find(name);
  if (it == drivers_.end()) return;
  Driver& d = it->second;
  d.last_seen = std::chrono::steady_clock::now();
  const std::string execution = ExecutionOf(message);
  if (!execution.empty() && execution != d.execution) {
    spdlog::warn("driver {}: a {} for execution {}, which it is not running: ignored", name,
                 driver::TypeOf(message), execution);
    return;
  }
  if (const auto* beat = std::get_if<driver::Heartbeat>(&message)) {
    (void)beat;  // liveness only: the daemon's own state of the driver is authoritative
  } else if (std::get_if<driver::Accepted>(&message)) {
    const auto pending = pending_.find(execution);
    store_.UpdateExecution(execution, ExecutionState::kRunning, "",
                           pending == pending_.end() ? "" : Text(pending->second.record));
    ExecutionsChanged(d.job);
    if (pending != pending_.end()) {
      // An adjustable arm set its springs to the dispatch's; a fixed one runs what it has.
      if (d.hello.adjustable_springs) d.hello.springs = pending->second.springs;
      d.spring_set = pending->second.spring_set;
    }
    d.state = "running";
    spdlog::info("execution {} accepted by {}", execution, name);
  } else if (const auto* refused = std::get_if<driver::Refused>(&message)) {
    EndExecution(d, ExecutionState::kRefused, refused->code + ": " + refused->reason, json());
  } else if (const auto* telemetry = std::get_if<driver::Telemetry>(&message)) {
    const auto samples = static_cast<std::int64_t>(telemetry->t.size());
    if (!store_.AppendTelemetry(execution, driver::Serialize(driver::DriverMessage(*telemetry)),
                                samples, options_.max_telemetry_samples)) {
      spdlog::debug("execution {}: telemetry beyond {} samples not stored", execution,
                    options_.max_telemetry_samples);
    }
  } else if (const auto* report = std::get_if<driver::Report>(&message)) {
    const json doc = {{"cycles", report->cycles},
                      {"measured", report->measured},
                      {"predicted", json()},
                      {"i_rms", report->i_rms},
                      {"tracking_error", report->tracking_error},
                      {"waypoint_distance", report->waypoint_distance}};
    EndExecution(d, ExecutionState::kCompleted, "", doc);
  } else if (const auto* failed = std::get_if<driver::Failed>(&message)) {
    EndExecution(d, ExecutionState::kAborted, "the driver failed: " + failed->reason, json());
  } else {
    spdlog::warn("driver {}: an unexpected {} ignored", name, driver::TypeOf(message));
  }
}

void DriverHub::Unregister(const std::string& name, const DriverLink* link,
                           const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = drivers_.find(name);
  if (it == drivers_.end() || it->second.link.get() != link) return;
  EndExecution(it->second, ExecutionState::kAborted,
               "the driver disconnected during the run (" + why + ")", json());
  spdlog::info("driver {} disconnected: {}", name, why);
  drivers_.erase(it);
}

DispatchOutcome DriverHub::Dispatch(const JobRecord& job, const std::string& name, int cycles,
                                    const driver::SpringChoice& springs) {
  const json task = json::parse(job.task, nullptr, false);
  const json result = json::parse(job.result, nullptr, false);
  // Re-planning for other springs is a solve of the link trajectory: outside the lock.
  auto built = driver::DispatchFromJob(task, result, "", job.id, cycles, springs);
  if (!built.ok()) {
    if (built.error->path.rfind("/springs", 0) == 0) {
      return {DispatchResult::kInvalidSprings, "", built.error->message, *built.error};
    }
    return {DispatchResult::kNotDispatchable, "",
            "job " + job.id + " cannot be dispatched: " + built.error->message, std::nullopt};
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = drivers_.find(name);
  if (it == drivers_.end()) {
    return {DispatchResult::kUnknownDriver, "", "no driver \"" + name + "\" connected",
            std::nullopt};
  }
  Driver& d = it->second;
  // Safe dispatch: a reference computed for one robot must not move another. Another joint
  // count is the driver's to refuse ("joint_count"), as it always was.
  const bool same_joints = built.message->theta.size() == static_cast<std::size_t>(d.hello.joints);
  if (!d.hello.model.is_null() && same_joints) {
    const std::vector<std::string> differences =
        proto::ModelDifferences(d.hello.model, built.message->robot, built.message->motor_inertia,
                                built.message->motors, d.hello.model_tolerance);
    if (!differences.empty()) {
      spdlog::warn("job {} not dispatched to {}: {} model difference(s)", job.id, name,
                   differences.size());
      return {DispatchResult::kModelDiffers, "",
              "job " + job.id + " cannot run on driver \"" + name +
                  "\": " + proto::DescribeModelDifferences(differences, d.hello.model_tolerance),
              std::nullopt};
    }
  }
  if (!d.execution.empty()) {
    return {DispatchResult::kBusy, "",
            "driver \"" + name + "\" is running execution " + d.execution, std::nullopt};
  }
  const ExecutionRecord e = store_.CreateExecution(job.id, name, cycles);
  built.message->execution = e.id;
  Pending pending;
  pending.springs = built.message->springs;
  pending.spring_set = built.message->spring_set;
  pending.record = {
      {"springs",
       {{"set", built.message->spring_set}, {"springs", SpringsList(built.message->springs)}}},
      {"predicted", built.message->predicted}};
  store_.UpdateExecution(e.id, ExecutionState::kDispatched, "", Text(pending.record));
  ExecutionsChanged(job.id);
  pending_[e.id] = std::move(pending);
  d.execution = e.id;
  d.job = job.id;
  d.executions += 1;
  d.link->Send(driver::Serialize(driver::DaemonMessage(*built.message)));
  spdlog::info("execution {}: job {} dispatched to {} for {} cycle(s)", e.id, job.id, name, cycles);
  return {DispatchResult::kDispatched, e.id, "", std::nullopt};
}

bool DriverHub::Abort(const std::string& execution, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [name, d] : drivers_) {
    if (d.execution == execution) {
      d.link->Send(driver::Serialize(driver::DaemonMessage(driver::Abort{execution, reason})));
      EndExecution(d, ExecutionState::kAborted, reason, json());
      return true;
    }
  }
  return false;
}

json DriverHub::List() const {
  std::lock_guard<std::mutex> lock(mutex_);
  json list = json::array();
  for (const auto& [name, d] : drivers_) {
    const json springs = SpringsList(d.hello.springs);
    json entry = {{"name", name},
                  {"joints", d.hello.joints},
                  {"actuator", d.hello.actuator},
                  {"state", d.state},
                  {"springs", springs},
                  {"adjustable_springs", d.hello.adjustable_springs},
                  {"spring_tolerance", d.hello.spring_tolerance},
                  {"software", d.hello.software},
                  {"connected_ms", d.connected_ms},
                  {"executions", d.executions}};
    if (!d.execution.empty()) entry["execution"] = d.execution;
    if (!d.spring_set.empty()) entry["spring_set"] = d.spring_set;
    entry["model"] = !d.hello.model.is_null();
    if (!d.hello.limits.empty()) {
      json limits = json::array();
      for (const auto& l : d.hello.limits) {
        json one = json::object();
        if (l.position_min) one["position_min"] = *l.position_min;
        if (l.position_max) one["position_max"] = *l.position_max;
        if (l.torque) one["torque"] = *l.torque;
        if (l.speed) one["speed"] = *l.speed;
        limits.push_back(one);
      }
      entry["limits"] = limits;
    }
    list.push_back(entry);
  }
  return list;
}

std::size_t DriverHub::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return drivers_.size();
}

void DriverHub::Watchdog() {
  const auto allowed = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(options_.heartbeat_s * options_.missed_heartbeats));
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    stop_.wait_for(lock, std::chrono::milliseconds(200));
    const auto now = std::chrono::steady_clock::now();
    for (auto it = drivers_.begin(); it != drivers_.end();) {
      if (now - it->second.last_seen > allowed) {
        EndExecution(it->second, ExecutionState::kAborted,
                     "the driver missed its heartbeats during the run", json());
        spdlog::warn("driver {} dropped: no heartbeat for {} intervals", it->first,
                     options_.missed_heartbeats);
        it->second.link->Close("missed heartbeats");
        it = drivers_.erase(it);
      } else {
        ++it;
      }
    }
  }
}

}  // namespace springtune::server
