// springtune-worker: the process the daemon runs each solve in (Debian's Ipopt cannot run two
// solves in one process). It reads JSON lines on stdin and answers JSON lines on stdout:
//
//   in   {"job": ID, "task": {...task document...}}     solve this (one at a time, in order)
//        {"cancel": ID}                                  stop job ID if it is running
//   out  {"job": ID, "event": "progress", "progress": {"harmonics": H, "iteration": I,
//         "objective": F, "infeasibility": V}}        after every optimiser iteration
//        {"job": ID, "event": "succeeded", "list": {...the result's list fields...},
//         "result": {...result document...}}
// (those two exactly as worker_protocol.hpp writes them: the daemon reads them as text)
//        {"job": ID, "event": "failed", "error": {"code", "message", "path"}}
//        {"job": ID, "event": "cancelled"}
//
// The task is validated here too (the same code as springtune solve). End of input: the
// running job finishes, then the worker exits 0. A line that is not one of the above is
// answered with {"event": "protocol_error", "error": {...}}.
#include <unistd.h>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "springtune/proto/error.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "worker_protocol.hpp"

namespace {

using nlohmann::json;

std::mutex out_mutex;
std::FILE* protocol_out = nullptr;  // the real stdout; fd 1 itself goes to stderr (see main)

void Emit(std::string text) {
  text += '\n';
  std::lock_guard<std::mutex> lock(out_mutex);
  std::fwrite(text.data(), 1, text.size(), protocol_out);
  std::fflush(protocol_out);
}

void Emit(const json& line) { Emit(line.dump(-1, ' ', false, json::error_handler_t::replace)); }

struct Inbox {
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<std::pair<std::string, json>> jobs;  // (id, task)
  bool closed = false;
  std::string running;  // the job being solved
  std::atomic<bool> stop{false};
};

// Reads stdin: jobs go to the queue, cancels act at once (queued or running).
void ReadInput(Inbox& inbox) {
  std::string line;
  while (std::getline(std::cin, line)) {
    if (line.empty()) continue;
    json msg = json::parse(line, nullptr, false);
    if (msg.is_discarded() || !msg.is_object()) {
      Emit({{"event", "protocol_error"},
            {"error",
             springtune::proto::ErrorDocument({"parse_error", "not a JSON object", ""})["error"]}});
      continue;
    }
    std::lock_guard<std::mutex> lock(inbox.mutex);
    if (msg.contains("cancel") && msg["cancel"].is_string()) {
      const std::string id = msg["cancel"];
      if (id == inbox.running) inbox.stop = true;
      for (auto it = inbox.jobs.begin(); it != inbox.jobs.end(); ++it) {
        if (it->first == id) {
          inbox.jobs.erase(it);
          Emit({{"job", id}, {"event", "cancelled"}});
          break;
        }
      }
    } else if (msg.contains("job") && msg["job"].is_string() && msg.contains("task")) {
      inbox.jobs.emplace_back(msg["job"].get<std::string>(), std::move(msg["task"]));
      inbox.ready.notify_one();
    } else {
      Emit({{"event", "protocol_error"},
            {"error",
             springtune::proto::ErrorDocument(
                 {"invalid_value", "expected {\"job\", \"task\"} or {\"cancel\"}", ""})["error"]}});
    }
  }
  std::lock_guard<std::mutex> lock(inbox.mutex);
  inbox.closed = true;
  inbox.ready.notify_one();
}

constexpr const char* kUsage =
    "usage: springtune-worker\n"
    "\n"
    "The process springtuned runs each solve in; not meant to be started by hand. It reads\n"
    "JSON lines on standard input and answers JSON lines on standard output:\n"
    "  in   {\"job\": ID, \"task\": {...}}   solve this task (one at a time, in order)\n"
    "       {\"cancel\": ID}                stop job ID\n"
    "  out  {\"job\": ID, \"event\": \"progress\" | \"succeeded\" | \"failed\" | \"cancelled\", "
    "...}\n"
    "End of input: the running job finishes, then the worker exits 0.\n";

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    }
    std::cerr << "springtune-worker: unknown argument \"" << arg << "\"\n\n" << kUsage;
    return 2;
  }
  // Ipopt and MUMPS may write to stdout (fd 1) on their own: the protocol gets a private copy
  // of the pipe, and fd 1 is pointed at stderr so that library output cannot corrupt a line.
  const int pipe_fd = dup(1);
  protocol_out = pipe_fd >= 0 ? fdopen(pipe_fd, "w") : nullptr;
  if (protocol_out == nullptr || dup2(2, 1) < 0) {
    std::perror("springtune-worker: cannot set up its output");
    return 1;
  }
  std::ios::sync_with_stdio(false);
  std::cin.tie(nullptr);  // cin would flush cout from the reader thread, outside any lock
  Inbox inbox;
  std::thread reader(ReadInput, std::ref(inbox));
  reader.detach();  // blocked in getline at exit: the process ends it
  while (true) {
    std::string id;
    json task_doc;
    {
      std::unique_lock<std::mutex> lock(inbox.mutex);
      inbox.ready.wait(lock, [&] { return !inbox.jobs.empty() || inbox.closed; });
      if (inbox.jobs.empty()) break;
      id = inbox.jobs.front().first;
      task_doc = std::move(inbox.jobs.front().second);
      inbox.jobs.pop_front();
      inbox.running = id;
      inbox.stop = false;
    }
    const springtune::proto::ParsedTask parsed = springtune::proto::ParseTaskJson(task_doc);
    if (!parsed.ok()) {
      Emit({{"job", id},
            {"event", "failed"},
            {"error", springtune::proto::ErrorDocument(*parsed.error)["error"]}});
      continue;
    }
    const auto outcome =
        springtune::proto::SolveTask(*parsed.task, [&](const springtune::IterationInfo& info) {
          Emit(springtune::server::ProgressLine(id, {{"harmonics", info.harmonics},
                                                     {"iteration", info.iteration},
                                                     {"objective", info.objective},
                                                     {"infeasibility", info.infeasibility}}));
          return !inbox.stop.load();
        });
    if (inbox.stop.load()) {
      Emit({{"job", id}, {"event", "cancelled"}});
    } else if (outcome.error) {
      Emit({{"job", id},
            {"event", "failed"},
            {"error", springtune::proto::ErrorDocument(*outcome.error)["error"]}});
    } else {
      Emit(springtune::server::SucceededLine(id, *outcome.result));
    }
    std::lock_guard<std::mutex> lock(inbox.mutex);
    inbox.running.clear();
  }
  return 0;
}
