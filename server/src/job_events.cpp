// The fan-out of job events (job_events.hpp).
#include "springtune/server/job_events.hpp"

#include <algorithm>

namespace springtune::server {
namespace {

// Bounds of what is kept for late subscribers: iterations a job, and running jobs.
constexpr std::size_t kRetainedIterations = 4096;
constexpr std::size_t kRetainedJobs = 256;
// Jobs whose order of states is kept: far more than can be between a commit and its `queued`.
constexpr std::size_t kAnnouncedJobs = 4096;

bool StatusIs(const std::string& data, const char* status) {
  return data.find(std::string("\"status\":\"") + status + '"') != std::string::npos;
}

}  // namespace

std::shared_ptr<void> JobEvents::Subscribe(const std::string& job, Listener listener) {
  std::uint64_t key = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    key = next_key_++;
    // Under the mutex: no iteration is heard twice or missed between the replay and the rest.
    if (const auto kept = retained_.find(job); kept != retained_.end()) {
      for (const std::string& data : kept->second) listener("progress", data);
    }
    listeners_.emplace(job, std::make_pair(key, std::move(listener)));
  }
  // The handle owns nothing but the unsubscription; the hub outlives every session.
  return std::shared_ptr<void>(nullptr, [this, job, key](void*) { Unsubscribe(job, key); });
}

std::string JobEvents::StateData(const std::string& job, const char* status) {
  return R"({"id":")" + job + R"(","status":")" + status + R"("})";
}

void JobEvents::Publish(const std::string& job, const std::string& event, const std::string& data) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (event == "state" && !InOrder(job, data)) return;
  Deliver(job, event, data);
}

bool JobEvents::InOrder(const std::string& job, const std::string& data) {
  const bool queued = StatusIs(data, "queued");
  if (announced_.count(job) != 0) return !queued;  // the job moved on: its queued went out
  if (announced_.size() >= kAnnouncedJobs) {
    announced_.erase(announced_order_.front());
    announced_order_.pop_front();
  }
  announced_.insert(job);
  announced_order_.push_back(job);
  if (!queued) Deliver(job, "state", StateData(job, "queued"));
  return true;
}

void JobEvents::Deliver(const std::string& job, const std::string& event, const std::string& data) {
  Retain(job, event, data);
  const auto [begin, end] = listeners_.equal_range(job);
  for (auto it = begin; it != end; ++it) it->second.second(event, data);
  if (event != "state") return;  // the list follows states, not every solver iteration
  const auto [all_begin, all_end] = listeners_.equal_range(kAllJobs);
  for (auto it = all_begin; it != all_end; ++it) it->second.second(event, data);
}

std::size_t JobEvents::Subscribers() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return listeners_.size();
}

void JobEvents::Retain(const std::string& job, const std::string& event, const std::string& data) {
  if (event == "progress") {
    const auto kept = retained_.find(job);
    if (kept == retained_.end()) return;  // not seen running here
    kept->second.push_back(data);
    if (kept->second.size() > kRetainedIterations) kept->second.pop_front();
    return;
  }
  if (event != "state") return;
  // A new attempt starts afresh; any other state ends what a late subscriber needs.
  const auto erase = [this](const std::string& id) {
    if (retained_.erase(id) == 0) return;
    retained_order_.erase(std::find(retained_order_.begin(), retained_order_.end(), id));
  };
  erase(job);
  if (!StatusIs(data, "running")) return;
  if (retained_.size() >= kRetainedJobs) erase(retained_order_.front());
  retained_[job];
  retained_order_.push_back(job);
}

void JobEvents::Unsubscribe(const std::string& job, std::uint64_t key) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto [begin, end] = listeners_.equal_range(job);
  for (auto it = begin; it != end; ++it) {
    if (it->second.first == key) {
      listeners_.erase(it);
      return;
    }
  }
}

}  // namespace springtune::server
