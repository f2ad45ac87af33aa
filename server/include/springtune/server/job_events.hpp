// The daemon's in-memory fan-out of job events to Server-Sent Events streams
// (GET /v1/jobs/{id}/events): the worker pool publishes each state change and each solver
// iteration; every open stream of that job receives it, in order. Nothing here is durable —
// the store is — so a stream that opens late starts from the job's stored state; but the
// iterations of a job that is running are kept here (bounded), and a new subscriber of that job
// hears them first (issue 17): a solve of a few ms may otherwise be half done between a
// client's 202 and its stream's subscription, and the client would miss its first iterations.
// A job's states reach every stream in the order they happened: the submit's `queued` is
// published after the store's commit, when a worker may have claimed the job already; so the
// first `running` of a job not yet announced brings its `queued` first, and the late `queued`
// is then dropped (seen by bench_daemon (e): 1 job in 60 went running before queued).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_set>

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
  // The data of a `state` event without an error: {"id": ID, "status": STATUS}.
  static std::string StateData(const std::string& job, const char* status);
  std::size_t Subscribers() const;

 private:
  void Unsubscribe(const std::string& job, std::uint64_t key);
  // Keeps a running job's iterations for late subscribers (under the mutex).
  void Retain(const std::string& job, const std::string& event, const std::string& data);
  void Deliver(const std::string& job, const std::string& event, const std::string& data);
  // Whether a `state` event is to go out (under the mutex): false for a late `queued`. Brings
  // the `queued` of a job first heard of running.
  bool InOrder(const std::string& job, const std::string& data);

  mutable std::mutex mutex_;
  std::uint64_t next_key_ = 0;
  std::multimap<std::string, std::pair<std::uint64_t, Listener>> listeners_;
  // The progress events of running jobs, oldest job first in `retained_order_`.
  std::map<std::string, std::deque<std::string>> retained_;
  std::deque<std::string> retained_order_;
  // The jobs whose state was published, oldest first (bounded: kAnnouncedJobs).
  std::unordered_set<std::string> announced_;
  std::deque<std::string> announced_order_;
};

}  // namespace springtune::server
