// Test helper: the real springtuned as a child process on 127.0.0.1:0 with its own data folder.
// Start reads the address the daemon prints on stdout; its log goes to a file, printed when a
// test fails. Kill(SIGKILL) is the crash of the durability tests; Terminate() the SIGTERM of a
// graceful stop.
#pragma once

#include <dirent.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace springtune::testing {

inline std::string MakeTempDir(const std::string& tag) {
  std::string tmpl = "/tmp/springtune-" + tag + "-XXXXXX";
  if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  return tmpl;
}

// True while the process runs; a zombie (dead, not yet reaped by whoever adopted it) is not.
// How many times `what` occurs in `text` (a daemon's log lines, say).
inline int CountOccurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

inline bool IsAlive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  const auto close_paren = text.rfind(')');
  if (close_paren == std::string::npos || close_paren + 2 >= text.size()) return false;
  return text[close_paren + 2] != 'Z' && text[close_paren + 2] != 'X';
}

class DaemonProcess {
 public:
  // `data` is kept between starts, so a restart finds the same store.
  explicit DaemonProcess(std::string data) : data_(std::move(data)) {}
  ~DaemonProcess() {
    if (pid_ > 0) Kill(SIGKILL);
  }

  // Starts springtuned with --listen 127.0.0.1:0 --data DATA and `args`; returns the URL.
  std::string Start(const std::vector<std::string>& args = {}) {
    int out[2];
    if (pipe(out) != 0) throw std::runtime_error("pipe failed");
    const std::string log = data_ + "/springtuned.log";
    std::vector<std::string> argv = {SPRINGTUNED, "--listen", "127.0.0.1:0", "--data", data_};
    argv.insert(argv.end(), args.begin(), args.end());
    pid_ = fork();
    if (pid_ == 0) {
      if (descriptor_limit > 0) {
        const rlimit limit{descriptor_limit, descriptor_limit};
        setrlimit(RLIMIT_NOFILE, &limit);
      }
      dup2(out[1], 1);
      const int err = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      dup2(err, 2);
      close(out[0]);
      std::vector<char*> raw;
      for (auto& a : argv) raw.push_back(a.data());
      raw.push_back(nullptr);
      execv(raw[0], raw.data());
      _exit(127);
    }
    close(out[1]);
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (line.find('\n') == std::string::npos) {
      pollfd fd{out[0], POLLIN, 0};
      if (std::chrono::steady_clock::now() > deadline || poll(&fd, 1, 100) < 0) break;
      char c[256];
      if (fd.revents == 0) continue;
      const ssize_t n = read(out[0], c, sizeof c);
      if (n <= 0) break;
      line.append(c, static_cast<std::size_t>(n));
    }
    stdout_fd_ = out[0];
    const std::string prefix = "springtuned listening on ";
    const auto at = line.find(prefix);
    if (at == std::string::npos) {
      int status = 0;
      waitpid(pid_, &status, 0);
      pid_ = -1;
      throw std::runtime_error("springtuned did not start: " + line + "\n" + Log());
    }
    url_ = line.substr(at + prefix.size(), line.find('\n', at) - at - prefix.size());
    return url_;
  }

  // Sends the signal and waits for the process; returns its wait status.
  int Kill(int sig) {
    if (pid_ <= 0) return -1;
    kill(pid_, sig);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    if (stdout_fd_ >= 0) close(stdout_fd_);
    stdout_fd_ = -1;
    return status;
  }
  int Terminate() { return Kill(SIGTERM); }

  // The springtune-worker children of the daemon.
  std::vector<pid_t> Workers() const {
    std::vector<pid_t> pids;
    DIR* proc = opendir("/proc");
    if (proc == nullptr) return pids;
    while (dirent* e = readdir(proc)) {
      const pid_t pid = static_cast<pid_t>(std::atoi(e->d_name));
      if (pid <= 0) continue;
      std::ifstream stat("/proc/" + std::string(e->d_name) + "/stat");
      std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
      const auto close_paren = text.rfind(')');
      if (close_paren == std::string::npos) continue;
      std::istringstream rest(text.substr(close_paren + 2));
      char state = 0;
      pid_t ppid = 0;
      rest >> state >> ppid;
      if (ppid == pid_ && text.find("(springtune-work") != std::string::npos) pids.push_back(pid);
    }
    closedir(proc);
    return pids;
  }

  std::string Log() const {
    std::ifstream in(data_ + "/springtuned.log");
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
  }

  const std::string& url() const { return url_; }
  // RLIMIT_NOFILE (soft and hard) of the daemon from its start; 0: the test's own.
  rlim_t descriptor_limit = 0;
  pid_t pid() const { return pid_; }
  const std::string& data() const { return data_; }

 private:
  std::string data_;
  std::string url_;
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
};

}  // namespace springtune::testing
