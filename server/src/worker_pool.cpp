// The pool of solver processes (worker_pool.hpp).
#include "springtune/server/worker_pool.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "worker_protocol.hpp"

namespace springtune::server {
namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

constexpr std::size_t kEarlyCancelMemory = 1024;

std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

std::string StateEvent(const std::string& id, JobState state, const json& error = nullptr) {
  json data = {{"id", id}, {"status", ToString(state)}};
  if (!error.is_null()) data["error"] = error;
  return Dump(data);
}

json ErrorBody(const std::string& code, const std::string& message) {
  return {{"code", code}, {"message", message}};
}

// The wall time a job may take: --job-timeout, or the task's own limit plus a grace, whichever
// is shorter. The own limit (proto/README.md): an optimize task's solver.time_limit (default
// 120 s); a given trajectory's integration.time_limit (default 60 s).
double JobLimitSeconds(const json& task, const WorkerPoolOptions& options) {
  auto number_at = [&](const json::json_pointer& at, double otherwise) {
    return task.contains(at) && task[at].is_number() ? task[at].get<double>() : otherwise;
  };
  const bool optimize = task.contains(json::json_pointer("/trajectory/optimize"));
  const double own =
      optimize ? number_at(json::json_pointer("/trajectory/optimize/solver/time_limit"), 120.0)
               : number_at(json::json_pointer("/integration/time_limit"), 60.0);
  return std::min(options.job_timeout_s, own + options.time_limit_grace_s);
}

}  // namespace

WorkerPool::WorkerPool(JobStore& store, JobEvents& events, Metrics& metrics,
                       WorkerPoolOptions options)
    : store_(store), events_(events), metrics_(metrics), options_(std::move(options)) {}

WorkerPool::~WorkerPool() { Stop(std::chrono::milliseconds(0)); }

bool WorkerPool::Start(std::string* error) {
  // One trial spawn, so that a missing or broken worker binary stops the daemon at start-up
  // with the reason instead of failing every job.
  if (options_.workers > 0) {
    auto probe = WorkerProcess::Spawn(options_.worker_binary, error);
    if (!probe) return false;
    probe->CloseInput();
    probe->Reap(2000);
  }
  for (int i = 0; i < options_.workers; ++i) {
    auto slot = std::make_unique<Slot>();
    slot->index = i;
    slots_.push_back(std::move(slot));
  }
  for (auto& slot : slots_) slot->thread = std::thread([this, s = slot.get()] { RunSlot(*s); });
  return true;
}

void WorkerPool::Wake() {
  std::lock_guard<std::mutex> lock(mutex_);
  ++generation_;
  wake_.notify_one();
}

void WorkerPool::Cancel(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& slot : slots_) {
    if (slot->job == id) {
      slot->cancel = true;
      return;
    }
  }
  // Not running here (yet): a slot may have claimed it a moment before the store cancelled it.
  early_cancels_.push_back(id);
  if (early_cancels_.size() > kEarlyCancelMemory) early_cancels_.pop_front();
}

bool WorkerPool::TakeEarlyCancel(const std::string& id) {
  const auto it = std::find(early_cancels_.begin(), early_cancels_.end(), id);
  if (it == early_cancels_.end()) return false;
  early_cancels_.erase(it);
  return true;
}

void WorkerPool::Stop(std::chrono::milliseconds grace) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_ && slots_.empty()) return;
    stopping_ = true;
    wake_.notify_all();
  }
  const auto deadline = Clock::now() + grace;
  while (busy_.load() > 0 && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  hard_stop_ = true;
  for (auto& slot : slots_) {
    if (slot->thread.joinable()) slot->thread.join();
  }
  slots_.clear();
}

void WorkerPool::RunSlot(Slot& slot) {
  std::unique_ptr<WorkerProcess> worker;
  while (true) {
    std::uint64_t seen = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) break;
      seen = generation_;
    }
    if (!worker) {
      std::string error;
      worker = WorkerProcess::Spawn(options_.worker_binary, &error);
      if (!worker) {
        spdlog::error("worker {}: {}; retrying in 1 s", slot.index, error);
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait_for(lock, std::chrono::seconds(1), [&] { return stopping_; });
        continue;
      }
      spdlog::debug("worker {}: started pid {}", slot.index, worker->pid());
    }
    RecordUnrecorded();
    std::optional<JobRecord> job;
    try {
      job = store_.ClaimNext();
      if (job) store_health_.Succeeded();  // a claim is a write
    } catch (const std::exception& e) {
      store_health_.Failed(e.what());
      spdlog::error("worker {}: the store failed to hand out a job: {}", slot.index, e.what());
    }
    if (!job) {
      // Woken by a submit; the timeout also picks up jobs another daemon queued (issue 7).
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait_for(lock, std::chrono::seconds(1),
                     [&] { return stopping_ || generation_ != seen; });
      continue;
    }
    ++busy_;
    RunJob(slot, worker, *job);
    --busy_;
  }
  if (worker) {
    worker->CloseInput();  // idle: it exits at once
    worker->Reap(2000);
  }
}

bool WorkerPool::RecordOutcome(const std::string& id, JobState state, const std::string& result,
                               const std::string& error, const proto::ResultListFields& list) {
  std::string failure;
  for (std::size_t attempt = 0; attempt <= options_.store_retry_delays.size(); ++attempt) {
    if (attempt > 0) std::this_thread::sleep_for(options_.store_retry_delays[attempt - 1]);
    try {
      const bool recorded = store_.Finish(id, state, result, error, list);
      store_health_.Succeeded();
      return recorded;  // false: no longer running (cancelled meanwhile), the outcome dropped
    } catch (const std::exception& e) {
      failure = e.what();
      store_health_.Failed(failure);
      spdlog::error("job {}: the store failed to record the outcome (attempt {}): {}", id,
                    attempt + 1, failure);
    }
  }
  // A short failure may fit where the result did not; else the slot tries again later.
  const std::string document =
      Dump({{"error", ErrorBody("store_failed",
                                "the daemon could not record the job's outcome: " + failure)}});
  {
    std::lock_guard<std::mutex> lock(mutex_);
    unrecorded_[id] = document;
  }
  RecordUnrecorded();
  return false;
}

void WorkerPool::RecordUnrecorded() {
  std::map<std::string, std::string> pending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending = unrecorded_;
  }
  for (const auto& [id, document] : pending) {
    bool recorded = false;
    try {
      recorded = store_.Finish(id, JobState::kFailed, "", document, {});
      store_health_.Succeeded();
    } catch (const std::exception& e) {
      store_health_.Failed(e.what());
      return;  // the store still refuses: the next round tries again
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      unrecorded_.erase(id);
    }
    if (recorded) {
      const json error = json::parse(document)["error"];
      spdlog::warn("job {} failed: store_failed: {}", id, error.value("message", ""));
      events_.Publish(id, "state", StateEvent(id, JobState::kFailed, error));
    }
  }
}

void WorkerPool::CheckStillOurs(Slot& slot, const JobRecord& job) {
  std::optional<JobRecord> now;
  try {
    now = store_.Get(job.id);
  } catch (const std::exception& e) {
    spdlog::warn("job {}: the store cannot be read: {}; the solve goes on", job.id, e.what());
    return;
  }
  if (now && now->state == JobState::kRunning && now->attempts == job.attempts) return;
  if (now && now->state == JobState::kCancelled) {
    // Cancelled through another daemon: its hook told that daemon's streams, not ours.
    spdlog::info("job {} cancelled through another daemon", job.id);
    events_.Publish(job.id, "state", StateEvent(job.id, JobState::kCancelled));
  } else {
    spdlog::warn("job {} is no longer this daemon's ({}, attempt {}): its solve stops", job.id,
                 now ? ToString(now->state) : "gone", now ? now->attempts : 0);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  slot.cancel = true;
}

void WorkerPool::RunJob(Slot& slot, std::unique_ptr<WorkerProcess>& worker, const JobRecord& job) {
  const std::string& id = job.id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    slot.job = id;
    slot.cancel = TakeEarlyCancel(id);
  }
  const auto started = Clock::now();
  spdlog::info("job {} running (attempt {}, worker {} pid {})", id, job.attempts, slot.index,
               worker->pid());
  events_.Publish(id, "state", StateEvent(id, JobState::kRunning));

  // A store call that throws (the database went away) is logged and taken as "not done": the
  // job is then left to the store's own recovery (a lease that runs out, or the next start).
  auto guarded = [&](const char* what, auto&& call) -> bool {
    try {
      const bool done = call();
      store_health_.Succeeded();
      return done;
    } catch (const std::exception& e) {
      store_health_.Failed(e.what());
      spdlog::error("job {}: the store failed to {}: {}", id, what, e.what());
      return false;
    }
  };

  auto store_progress = [&](const std::string& progress) {
    guarded("store progress", [&] { return store_.UpdateProgress(id, progress); });
  };
  auto fail = [&](const std::string& code, const std::string& message) {
    const json error = ErrorBody(code, message);
    if (RecordOutcome(id, JobState::kFailed, "", Dump({{"error", error}}), {})) {
      spdlog::warn("job {} failed: {}: {}", id, code, message);
      events_.Publish(id, "state", StateEvent(id, JobState::kFailed, error));
    }
  };
  auto replace_worker = [&](const char* why) {
    worker->Kill();
    const std::string how = worker->Reap(1000);
    spdlog::warn("worker {}: replaced ({}; {})", slot.index, why, how);
    metrics_.CountWorkerRestart();
    worker.reset();
  };

  const json task = json::parse(job.task, nullptr, false);
  const double limit_s =
      task.is_discarded() ? options_.job_timeout_s : JobLimitSeconds(task, options_);
  const auto deadline =
      started + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(limit_s));
  bool cancel_sent = false;
  Clock::time_point cancel_sent_at;
  Clock::time_point last_progress_store;
  Clock::time_point last_store_check = started;
  std::string latest_progress;
  bool done = true;
  if (task.is_discarded()) {
    fail("solver_failed", "the stored task is not JSON");
  } else if (!worker->Send(Dump({{"job", id}, {"task", task}}))) {
    fail("worker_crashed", "the worker process could not take the job: it " + worker->Reap(1000));
    metrics_.CountWorkerRestart();
    worker.reset();
  } else {
    done = false;
  }
  auto succeed = [&](const SucceededText& outcome) {
    if (!latest_progress.empty()) store_progress(latest_progress);
    const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
    if (RecordOutcome(id, JobState::kSucceeded, outcome.result, "", outcome.list)) {
      metrics_.ObserveSolveSeconds(seconds);
      spdlog::info("job {} succeeded in {:.1f} ms", id, seconds * 1e3);
      events_.Publish(id, "state", StateEvent(id, JobState::kSucceeded));
    }
  };
  const JobLineReader lines_of_job(id);
  std::vector<std::string> lines;
  while (!done) {
    lines.clear();
    const auto status = worker->Read(50, &lines);
    for (const std::string& line : lines) {
      if (const auto outcome = lines_of_job.Succeeded(line)) {
        succeed(*outcome);
        done = true;
        break;
      }
      if (auto progress = lines_of_job.Progress(line)) {
        latest_progress = std::move(*progress);
        events_.Publish(id, "progress", latest_progress);
        // Every iteration reaches the streams; the store (a durable write) gets it 4 times a
        // second at most, since losing progress to a crash costs nothing.
        if (Clock::now() - last_progress_store >= options_.progress_store_interval) {
          store_progress(latest_progress);
          last_progress_store = Clock::now();
          latest_progress.clear();
        }
        continue;
      }
      // The other lines are rare (worker_main.cpp): read as documents.
      json msg = json::parse(line, nullptr, false);
      if (msg.is_discarded() || !msg.is_object() || !msg.contains("event")) {
        spdlog::warn("worker {}: unreadable line ignored", slot.index);
        continue;
      }
      const std::string event = msg.value("event", "");
      if (event == "protocol_error") {
        spdlog::error("worker {}: protocol error: {}", slot.index, Dump(msg["error"]));
        continue;
      }
      if (msg.value("job", "") != id) continue;  // a late line of an earlier job
      if (event == "failed") {
        const json error = msg.contains("error") ? msg["error"] : ErrorBody("solver_failed", "");
        if (RecordOutcome(id, JobState::kFailed, "", Dump({{"error", error}}), {})) {
          spdlog::info("job {} failed: {}", id, error.value("code", ""));
          events_.Publish(id, "state", StateEvent(id, JobState::kFailed, error));
        }
        done = true;
      } else if (event == "cancelled") {
        spdlog::info("job {} cancelled; its solve stopped", id);
        done = true;
      }
    }
    if (done) break;
    if (status == WorkerProcess::ReadStatus::kEnded) {
      const std::string how = worker->Reap(1000);
      fail("worker_crashed", "the worker process solving this job " + how);
      metrics_.CountWorkerRestart();
      worker.reset();
      break;
    }
    const auto now = Clock::now();
    if (!slot.cancel && now - last_store_check >= options_.store_check_interval) {
      last_store_check = now;
      CheckStillOurs(slot, job);
    }
    if (slot.cancel && !cancel_sent) {
      cancel_sent = worker->Send(Dump({{"cancel", id}}));
      cancel_sent_at = now;
    }
    if (cancel_sent && now - cancel_sent_at > options_.cancel_grace) {
      spdlog::info("job {} cancelled; its worker did not stop in time", id);
      replace_worker("a cancelled solve did not stop");
      break;
    }
    if (now > deadline) {
      char limit[32];
      std::snprintf(limit, sizeof limit, "%g", limit_s);
      fail("time_limit", std::string("the job ran past its time limit of ") + limit + " s");
      replace_worker("time limit");
      break;
    }
    if (hard_stop_) {
      replace_worker("the daemon is stopping");
      if (guarded("requeue", [&] { return store_.Requeue(id); })) {
        spdlog::info("job {} requeued: the daemon stopped", id);
      }
      break;
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  slot.job.clear();
  slot.cancel = false;
}

}  // namespace springtune::server
