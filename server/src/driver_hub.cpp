// The registry of connected arm drivers (driver_hub.hpp).
#include "springtune/server/driver_hub.hpp"

#include <spdlog/spdlog.h>

#include <utility>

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
    : store_(store), options_(options), watchdog_([this] { Watchdog(); }) {}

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
  spdlog::info("driver {} connected: {} joints, {}, {}", hello.name, hello.joints, hello.actuator,
               hello.software);
  return std::nullopt;
}

void DriverHub::EndExecution(Driver& d, ExecutionState state, const std::string& reason,
                             const std::string& report) {
  if (d.execution.empty()) return;
  if (store_.UpdateExecution(d.execution, state, reason, report)) {
    spdlog::info("execution {} on {}: {}{}{}", d.execution, d.hello.name, ToString(state),
                 reason.empty() ? "" : ": ", reason);
  }
  predicted_.erase(d.execution);
  d.execution.clear();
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
    store_.UpdateExecution(execution, ExecutionState::kRunning, "", "");
    d.state = "running";
    spdlog::info("execution {} accepted by {}", execution, name);
  } else if (const auto* refused = std::get_if<driver::Refused>(&message)) {
    EndExecution(d, ExecutionState::kRefused, refused->code + ": " + refused->reason, "");
  } else if (const auto* telemetry = std::get_if<driver::Telemetry>(&message)) {
    const auto samples = static_cast<std::int64_t>(telemetry->t.size());
    if (!store_.AppendTelemetry(execution, driver::Serialize(driver::DriverMessage(*telemetry)),
                                samples, options_.max_telemetry_samples)) {
      spdlog::debug("execution {}: telemetry beyond {} samples not stored", execution,
                    options_.max_telemetry_samples);
    }
  } else if (const auto* report = std::get_if<driver::Report>(&message)) {
    json doc = {{"cycles", report->cycles},
                {"measured", report->measured},
                {"predicted", predicted_.count(execution) ? predicted_[execution] : json()},
                {"i_rms", report->i_rms},
                {"tracking_error", report->tracking_error},
                {"waypoint_distance", report->waypoint_distance}};
    EndExecution(d, ExecutionState::kCompleted, "",
                 doc.dump(-1, ' ', false, json::error_handler_t::replace));
  } else if (const auto* failed = std::get_if<driver::Failed>(&message)) {
    EndExecution(d, ExecutionState::kAborted, "the driver failed: " + failed->reason, "");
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
               "the driver disconnected during the run (" + why + ")", "");
  spdlog::info("driver {} disconnected: {}", name, why);
  drivers_.erase(it);
}

DispatchOutcome DriverHub::Dispatch(const JobRecord& job, const std::string& name, int cycles) {
  const json task = json::parse(job.task, nullptr, false);
  const json result = json::parse(job.result, nullptr, false);
  auto built = driver::DispatchFromJob(task, result, "", job.id, cycles);
  if (!built.ok()) {
    return {409, "", "not_dispatchable",
            "job " + job.id + " cannot be dispatched: " + built.error->message};
  }
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = drivers_.find(name);
  if (it == drivers_.end()) return {404, "", "not_found", "no driver \"" + name + "\" connected"};
  Driver& d = it->second;
  if (!d.execution.empty()) {
    return {409, "", "busy", "driver \"" + name + "\" is running execution " + d.execution};
  }
  const ExecutionRecord e = store_.CreateExecution(job.id, name, cycles);
  built.message->execution = e.id;
  predicted_[e.id] = built.message->predicted;
  d.execution = e.id;
  d.executions += 1;
  d.link->Send(driver::Serialize(driver::DaemonMessage(*built.message)));
  spdlog::info("execution {}: job {} dispatched to {} for {} cycle(s)", e.id, job.id, name, cycles);
  return {202, e.id, "", ""};
}

bool DriverHub::Abort(const std::string& execution, const std::string& reason) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& [name, d] : drivers_) {
    if (d.execution == execution) {
      d.link->Send(driver::Serialize(driver::DaemonMessage(driver::Abort{execution, reason})));
      EndExecution(d, ExecutionState::kAborted, reason, "");
      return true;
    }
  }
  return false;
}

json DriverHub::List() const {
  std::lock_guard<std::mutex> lock(mutex_);
  json list = json::array();
  for (const auto& [name, d] : drivers_) {
    json springs = json::array();
    for (const auto& s : d.hello.springs) {
      json one = {{"stiffness", s.rigid ? json() : json(s.stiffness)}, {"rigid", s.rigid}};
      if (s.preload) one["preload"] = *s.preload;
      springs.push_back(one);
    }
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
                     "the driver missed its heartbeats during the run", "");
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
