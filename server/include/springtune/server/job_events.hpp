// The daemon's in-memory fan-out of job events to Server-Sent Events streams
// (GET /v1/jobs/{id}/events): the worker pool publishes each state change and each solver
// iteration; every open stream of that job receives it, in order. Nothing here is durable —
// the store is — so a stream that opens late starts from the job's stored state; but the
// iterations of a job that is running are kept here (bounded), and a new subscriber of that job
// hears them first (issue 17): a solve of a few ms may otherwise be half done between a
// client's 202 and its stream's subscription, and the client would miss its first iterations.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace springtune::server {

class JobEvents {
 public:
  // Called on the publishing thread with the mutex held: it must only hand the event on
  // (post it to the session's executor), never block or call back into JobEvents.
  using Listener = std::function<void(const std::string& event, const std::string& data)>;

  // Subscribed under this name, a listener gets every job's `state` events (GET /v1/events).
  static constexpr const char* kAllJobs = "*";

  // Keeps the listener registered until the returned handle is destroyed.
  std::shared_ptr<void> Subscribe(const std::string& job, Listener listener);
  void Publish(const std::string& job, const std::string& event, const std::string& data);
  std::size_t Subscribers() const;

 private:
  void Unsubscribe(const std::string& job, std::uint64_t key);
  // Keeps a running job's iterations for late subscribers (under the mutex).
  void Retain(const std::string& job, const std::string& event, const std::string& data);

  mutable std::mutex mutex_;
  std::uint64_t next_key_ = 0;
  std::multimap<std::string, std::pair<std::uint64_t, Listener>> listeners_;
  // The progress events of running jobs, oldest job first in `retained_order_`.
  std::map<std::string, std::deque<std::string>> retained_;
  std::deque<std::string> retained_order_;
};

}  // namespace springtune::server
