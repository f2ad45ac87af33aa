// How `springtune submit --wait` and `springtune watch` show a job's event stream
// (server/API.md `GET /v1/jobs/{id}/events`) on standard error. On a terminal, one line redrawn
// in place with '\r': a spinner (the solver's iteration count has no known total, so there is
// no percentage to draw), the state, the latest progress (harmonics, iteration, objective,
// infeasibility) and the seconds elapsed; a ticker thread redraws it eight times a second so
// that the spinner and the clock move while the solver is quiet or the job waits in the queue.
// Anywhere else (a log file, a pipe, CI), one plain line per event and nothing redrawn, so that
// logs stay readable and greppable. The formatting is pure functions, for the tests.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <string>
#include <thread>

namespace springtune::client {

// What the events have said so far.
struct JobProgress {
  std::string status;  // of the last `state` event; empty before the first
  std::optional<long long> harmonics;
  std::optional<long long> iteration;
  std::optional<double> objective;
  std::optional<double> infeasibility;
};

void ApplyEvent(JobProgress& progress, const std::string& event, const nlohmann::json& data);

// The line for a log: "state running", "state failed solver_failed: MESSAGE",
// "harmonics 3 iteration 12 objective 1.234e-02 infeasibility 0.0e+00" (fields the event
// lacks are left out), or "EVENT DATA" for an event this client does not know.
std::string PlainEventLine(const std::string& event, const nlohmann::json& data);

// The terminal line, without '\r': "| running  4.2 s  harm 3  iter 12  obj 1.234e-02  infeas
// 0.0e+00" (short labels, so that an hour's run still fits 80 columns), the spinner frame chosen by
// `tick`, no spinner once the status is final. At most columns - 1 characters, because a line that
// fills the last column wraps on some terminals and '\r' then redraws only the wrapped part: fields
// that do not fit are left out from the end, whole.
std::string TerminalLine(const JobProgress& progress, std::size_t tick, double elapsed_s,
                         std::size_t columns);

class ProgressDisplay {
 public:
  ProgressDisplay(std::ostream& out, bool terminal, std::size_t columns = 80);
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;
  ~ProgressDisplay();

  void OnEvent(const std::string& event, const nlohmann::json& data);
  // A line of its own ("submitted ID", "the stream broke; watching again"), above the redrawn
  // line on a terminal.
  void Note(const std::string& line);
  // Stops the ticker and ends the redrawn line, so that what follows starts on a line of its
  // own. Idempotent; the destructor calls it.
  void Finish();

 private:
  void DrawLocked();
  void Tick();

  std::ostream& out_;
  const bool terminal_;
  const std::size_t columns_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::mutex mutex_;
  std::condition_variable wake_;
  JobProgress progress_;
  std::size_t tick_ = 0;
  std::size_t drawn_ = 0;  // characters on the terminal line now, to blank a shorter redraw
  bool finished_ = false;
  std::thread ticker_;
};

}  // namespace springtune::client
