// One springtune-worker child process and its two pipes (worker_main.cpp speaks the protocol):
// spawn, send a line, read whole lines with a timeout, kill, reap and say how it ended.
// fork/exec by hand rather than posix_spawn: the child must close every descriptor it
// inherited (Asio's sockets are not close-on-exec, and a worker holding the listening socket
// would keep a restarted daemon from binding) and must die with the daemon (PR_SET_PDEATHSIG),
// which posix_spawn cannot do.
#pragma once

#include <sys/types.h>

#include <memory>
#include <string>
#include <vector>

namespace springtune::server {

class WorkerProcess {
 public:
  // Starts `binary`; nothing (and `error` says why) when it cannot be executed.
  static std::unique_ptr<WorkerProcess> Spawn(const std::string& binary, std::string* error);
  ~WorkerProcess();  // kills and reaps a worker still running
  WorkerProcess(const WorkerProcess&) = delete;
  WorkerProcess& operator=(const WorkerProcess&) = delete;

  // Writes one line (a newline is added). False when the worker is gone.
  bool Send(const std::string& line);

  enum class ReadStatus { kOk, kEnded };
  // Waits up to timeout_ms for output and appends every complete line to `lines`. kEnded once
  // the worker closed its output (it exited or died).
  ReadStatus Read(int timeout_ms, std::vector<std::string>* lines);

  // Closes the worker's input: it finishes its job, then exits.
  void CloseInput();
  void Kill();
  // Waits for the process to end (up to wait_ms, then kills it) and says how it ended, e.g.
  // "exited with status 1" or "killed by signal 9 (Killed)".
  std::string Reap(int wait_ms);
  pid_t pid() const { return pid_; }

 private:
  WorkerProcess() = default;
  pid_t pid_ = -1;
  int to_child_ = -1;
  int from_child_ = -1;
  std::string pending_;  // output after the last newline
};

}  // namespace springtune::server
