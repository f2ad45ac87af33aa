// The fan-out of job events (job_events.hpp).
#include "springtune/server/job_events.hpp"

namespace springtune::server {

std::shared_ptr<void> JobEvents::Subscribe(const std::string& job, Listener listener) {
  std::uint64_t key = 0;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    key = next_key_++;
    listeners_.emplace(job, std::make_pair(key, std::move(listener)));
  }
  // The handle owns nothing but the unsubscription; the hub outlives every session.
  return std::shared_ptr<void>(nullptr, [this, job, key](void*) { Unsubscribe(job, key); });
}

void JobEvents::Publish(const std::string& job, const std::string& event, const std::string& data) {
  std::lock_guard<std::mutex> lock(mutex_);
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
