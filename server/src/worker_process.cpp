// The worker child process (worker_process.hpp).
#include "springtune/server/worker_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <thread>

namespace springtune::server {
namespace {

void CloseFd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

std::unique_ptr<WorkerProcess> WorkerProcess::Spawn(const std::string& binary, std::string* error) {
  int in[2], out[2], exec_status[2];
  if (::pipe2(in, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    return nullptr;
  }
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(exec_status, O_CLOEXEC) != 0) {
    *error = std::string("pipe: ") + std::strerror(errno);
    ::close(in[0]);
    ::close(in[1]);
    return nullptr;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    *error = std::string("fork: ") + std::strerror(errno);
    for (int fd : {in[0], in[1], out[0], out[1], exec_status[0], exec_status[1]}) ::close(fd);
    return nullptr;
  }
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(in[0], 0);
    ::dup2(out[1], 1);
    const int status_fd = ::fcntl(exec_status[1], F_DUPFD_CLOEXEC, 3);
    ::close_range(3, status_fd - 1, 0);
    ::close_range(static_cast<unsigned>(status_fd) + 1, ~0U, 0);
    ::signal(SIGPIPE, SIG_DFL);
    ::execl(binary.c_str(), binary.c_str(), static_cast<char*>(nullptr));
    const int why = errno;
    [[maybe_unused]] const ssize_t n = ::write(status_fd, &why, sizeof why);
    ::_exit(127);
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(exec_status[1]);
  int why = 0;
  ssize_t n = 0;
  do {
    n = ::read(exec_status[0], &why, sizeof why);
  } while (n < 0 && errno == EINTR);
  ::close(exec_status[0]);
  if (n > 0) {  // exec failed: the close-on-exec pipe carried its errno
    ::waitpid(pid, nullptr, 0);
    ::close(in[1]);
    ::close(out[0]);
    *error = "cannot execute " + binary + ": " + std::strerror(why);
    return nullptr;
  }
  std::unique_ptr<WorkerProcess> p(new WorkerProcess());
  p->pid_ = pid;
  p->to_child_ = in[1];
  p->from_child_ = out[0];
  return p;
}

WorkerProcess::~WorkerProcess() {
  if (pid_ > 0) {
    Kill();
    Reap(1000);
  }
  CloseFd(to_child_);
  CloseFd(from_child_);
}

bool WorkerProcess::Send(const std::string& line) {
  if (to_child_ < 0) return false;
  const std::string text = line + "\n";
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(to_child_, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;  // EPIPE: the worker is gone (SIGPIPE is ignored by the daemon)
    done += static_cast<std::size_t>(n);
  }
  return true;
}

WorkerProcess::ReadStatus WorkerProcess::Read(int timeout_ms, std::vector<std::string>* lines) {
  if (from_child_ < 0) return ReadStatus::kEnded;
  pollfd fd{from_child_, POLLIN, 0};
  const int ready = ::poll(&fd, 1, timeout_ms);
  if (ready <= 0) return ReadStatus::kOk;  // timeout or EINTR
  char buffer[65536];
  const ssize_t n = ::read(from_child_, buffer, sizeof buffer);
  if (n < 0 && (errno == EINTR || errno == EAGAIN)) return ReadStatus::kOk;
  if (n <= 0) {
    CloseFd(from_child_);
    return ReadStatus::kEnded;
  }
  pending_.append(buffer, static_cast<std::size_t>(n));
  std::size_t start = 0;
  for (std::size_t nl = pending_.find('\n'); nl != std::string::npos;
       nl = pending_.find('\n', start)) {
    lines->push_back(pending_.substr(start, nl - start));
    start = nl + 1;
  }
  pending_.erase(0, start);
  return ReadStatus::kOk;
}

void WorkerProcess::CloseInput() { CloseFd(to_child_); }

void WorkerProcess::Kill() {
  if (pid_ > 0) ::kill(pid_, SIGKILL);
}

std::string WorkerProcess::Reap(int wait_ms) {
  if (pid_ <= 0) return "already reaped";
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  pid_t got = 0;
  while ((got = ::waitpid(pid_, &status, WNOHANG)) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      got = ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  pid_ = -1;
  CloseFd(to_child_);
  CloseFd(from_child_);
  if (got < 0) return std::string("lost: ") + std::strerror(errno);
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "killed by signal " + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  }
  return "ended";
}

}  // namespace springtune::server
