// Test helper: a throwaway PostgreSQL server (issue 7) for the tests of the shared job store.
// A cluster made with Debian's initdb under a temp folder owned by the `postgres` user (the
// server refuses to run as root), started by pg_ctl on 127.0.0.1 at a free port with fsync off,
// stopped and deleted by the destructor, which also runs when a test fails; Stop and Start in
// between play a database that goes away and comes back. The programs come
// from `pg_config --bindir` (Debian keeps them out of PATH). No silent skip: without them the
// tests fail, saying that scripts/setup.sh installs postgresql. CreateDatabase gives every test
// a database of its own, so the tests of one process share one server without sharing data.
#pragma once

#include <fcntl.h>
#include <libpq-fe.h>
#include <netinet/in.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace springtune::testing {

class PostgresCluster {
 public:
  PostgresCluster() {
    bin_ = BinDir();
    char tmpl[] = "/tmp/springtune-pg-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) throw std::runtime_error("mkdtemp failed");
    dir_ = tmpl;
    if (geteuid() == 0) {
      const passwd* pg = getpwnam("postgres");
      if (pg == nullptr || chown(dir_.c_str(), pg->pw_uid, pg->pw_gid) != 0) {
        Remove();
        throw std::runtime_error("no `postgres` user to own " + dir_ +
                                 ": scripts/setup.sh installs postgresql");
      }
    }
    if (Run({bin_ + "/initdb", "-N", "-A", "trust", "-U", "postgres", "-D", dir_ + "/data"}) != 0) {
      const std::string log = Log();
      Remove();
      throw std::runtime_error("initdb failed:\n" + log);
    }
    port_ = FreePort();
    try {
      Start();
    } catch (const std::exception&) {
      Remove();
      throw;
    }
  }
  ~PostgresCluster() { Remove(); }
  PostgresCluster(const PostgresCluster&) = delete;
  PostgresCluster& operator=(const PostgresCluster&) = delete;

  // The server goes down as on a crash (its clients' connections break) and comes back on the
  // same port with the same data: the database connection dropped mid-run (issue 18).
  void Stop() {
    if (!started_) return;
    if (Run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "immediate", "-w", "stop"}) != 0) {
      throw std::runtime_error("pg_ctl stop failed:\n" + Log());
    }
    started_ = false;
  }
  void Start() {
    if (started_) return;
    const std::string options = "-c listen_addresses=127.0.0.1 -p " + std::to_string(port_) +
                                " -k " + dir_ + " -c fsync=off -c max_connections=200";
    if (Run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-l", dir_ + "/server.log", "-w", "-t", "60",
             "-o", options, "start"}) != 0) {
      throw std::runtime_error("pg_ctl start failed:\n" + Log());
    }
    started_ = true;
  }

  int port() const { return port_; }
  std::string Url(const std::string& database = "postgres") const {
    return "postgres://postgres@127.0.0.1:" + std::to_string(port_) + "/" + database;
  }

  // A new empty database; returns its URL.
  std::string CreateDatabase() {
    const std::string name = "t" + std::to_string(getpid()) + "_" + std::to_string(++databases_);
    PGconn* conn = PQconnectdb(Url().c_str());
    PGresult* r = PQexec(conn, ("CREATE DATABASE " + name).c_str());
    const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
    const std::string why = PQerrorMessage(conn);
    PQclear(r);
    PQfinish(conn);
    if (!ok) throw std::runtime_error("CREATE DATABASE " + name + ": " + why);
    return Url(name);
  }

  // The server's log and that of the last command.
  std::string Log() const {
    std::stringstream text;
    for (const char* name : {"/command.log", "/server.log"}) {
      std::ifstream in(dir_ + name);
      text << in.rdbuf();
    }
    return text.str();
  }

 private:
  static std::string BinDir() {
    std::string dir;
    if (FILE* p = popen("pg_config --bindir 2>/dev/null", "r")) {
      char line[4096] = {};
      if (std::fgets(line, sizeof line, p) != nullptr) dir = line;
      pclose(p);
    }
    while (!dir.empty() && (dir.back() == '\n' || dir.back() == ' ')) dir.pop_back();
    if (!dir.empty() && std::filesystem::exists(dir + "/initdb")) return dir;
    // libpq-dev and the server may come in different major versions: take the server's.
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator("/usr/lib/postgresql", ec)) {
      if (std::filesystem::exists(e.path() / "bin" / "initdb")) return (e.path() / "bin").string();
    }
    throw std::runtime_error("PostgreSQL's initdb is missing (pg_config --bindir: \"" + dir +
                             "\"): scripts/setup.sh installs postgresql and libpq-dev");
  }

  static int FreePort() {
    const int fd = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t size = sizeof a;
    int port = 0;
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &size) == 0) {
      port = ntohs(a.sin_port);
    }
    close(fd);
    if (port == 0) throw std::runtime_error("no free port");
    return port;
  }

  // Runs a PostgreSQL program (as `postgres` when we are root); its output goes to command.log.
  int Run(std::vector<std::string> argv) const {
    if (geteuid() == 0) argv.insert(argv.begin(), {"runuser", "-u", "postgres", "--"});
    const std::string log = dir_ + "/command.log";
    const pid_t pid = fork();
    if (pid == 0) {
      const int out = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(out, 1);
      dup2(out, 2);
      std::vector<char*> raw;
      for (auto& a : argv) raw.push_back(a.data());
      raw.push_back(nullptr);
      execvp(raw[0], raw.data());
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  void Remove() {
    if (dir_.empty()) return;
    if (started_) Run({bin_ + "/pg_ctl", "-D", dir_ + "/data", "-m", "immediate", "-w", "stop"});
    started_ = false;
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
    dir_.clear();
  }

  std::string bin_, dir_;
  int port_ = 0;
  int databases_ = 0;
  bool started_ = false;
};

// The one cluster of a test process, made on first use and removed at exit. Throws the reason
// (again on every call) when it cannot be made.
inline PostgresCluster& SharedPostgresCluster() {
  static std::string error;
  static std::unique_ptr<PostgresCluster> cluster = [] {
    try {
      return std::make_unique<PostgresCluster>();
    } catch (const std::exception& e) {
      error = e.what();
      return std::unique_ptr<PostgresCluster>();
    }
  }();
  if (!cluster) throw std::runtime_error("no PostgreSQL for the test: " + error);
  return *cluster;
}

}  // namespace springtune::testing
