// springtuned: the daemon (contract.md "Programs", server/API.md). Wires the pieces together:
// the job store (SQLite under --data, or a PostgreSQL database that several daemons share with
// --store postgres://...: issue 7), the pure router, the Beast HTTP server on a few I/O
// threads, the pool of springtune-worker processes, the event fan-out for SSE and the metrics.
// Every flag can also come from the environment (SPRINGTUNED_LISTEN for --listen, ...); a flag
// wins over its variable. SIGTERM or SIGINT: stop accepting, let running solves finish within
// --grace seconds, requeue the rest, exit 0.
#include <signal.h>
#include <sys/resource.h>
#include <unistd.h>

#include <spdlog/async.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "springtune/server/http_server.hpp"
#include "springtune/server/job_document_cache.hpp"
#include "springtune/server/job_events.hpp"
#include "springtune/server/job_store.hpp"
#include "springtune/server/metrics.hpp"
#include "springtune/server/router.hpp"
#include "springtune/server/static_assets.hpp"
#include "springtune/server/worker_pool.hpp"

#ifndef SPRINGTUNE_VERSION
#define SPRINGTUNE_VERSION "unknown"
#endif

namespace {

namespace fs = std::filesystem;
using springtune::server::DriverHub;
using springtune::server::DriverHubOptions;
using springtune::server::HttpServer;
using springtune::server::HttpServerOptions;
using springtune::server::JobDocumentCache;
using springtune::server::JobEvents;
using springtune::server::JobState;
using springtune::server::JobStore;
using springtune::server::Metrics;
using springtune::server::OpenPostgresJobStore;
using springtune::server::OpenSqliteJobStore;
using springtune::server::PostgresStoreOptions;
using springtune::server::RedactedConninfo;
using springtune::server::Router;
using springtune::server::RouterConfig;
using springtune::server::StaticAssets;
using springtune::server::TokenTable;
using springtune::server::WorkerPool;
using springtune::server::WorkerPoolOptions;

struct Flag {
  const char* name;
  const char* metavar;
  std::string value;  // the default until set
  const char* help;
};

std::vector<Flag> Flags() {
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  return {
      {"listen", "HOST:PORT", "127.0.0.1:8080", "address to serve on; port 0 picks a free port"},
      {"data", "DIR", ".", "folder of the embedded job store (springtune.db), made if missing"},
      {"store", "URL", "",
       "job store shared by several daemons: postgres://USER[:PASSWORD]@HOST[:PORT]/DB "
       "(or postgresql://); empty: SQLite under --data"},
      {"lease", "SECONDS", "10",
       "with a PostgreSQL --store: a running job stays this daemon's that long past its last "
       "renewal (every third of it); a daemon silent longer has its jobs taken by another"},
      {"workers", "N", std::to_string(cores), "solver processes (0: store and serve only)"},
      {"tokens", "FILE", "", "bearer tokens, `TOKEN ROLE[,ROLE...]` a line; none: open, loopback"},
      {"log-level", "LEVEL", "info", "trace, debug, info, warn, error or off"},
      {"access-log", "EVERY", "1",
       "log one request in EVERY at info level (1: all, 0: none); the log never blocks an I/O "
       "thread"},
      {"cache-mb", "MB", "64",
       "memory for the encoded documents of finished jobs, served without a store read "
       "(0: none)"},
      {"io-threads", "N", "2", "HTTP I/O threads (they never solve)"},
      {"max-body", "BYTES", "1048576", "largest request body; 413 beyond"},
      {"max-connections", "N", "1024", "open connections; 503 beyond"},
      {"max-queued", "N", "10000", "queued jobs; 429 with Retry-After beyond"},
      {"read-timeout", "SECONDS", "30", "time a request (or an idle keep-alive) may take"},
      {"job-timeout", "SECONDS", "600",
       "wall-time cap of any job (an optimize task's own "
       "solver.time_limit + 10 s when shorter)"},
      {"max-attempts", "N", "3",
       "times a job interrupted by a daemon crash is run before it "
       "fails with \"interrupted\""},
      {"grace", "SECONDS", "30", "on SIGTERM, time running solves get to finish"},
      {"worker", "PATH", "", "the springtune-worker executable (default: beside springtuned)"},
      {"heartbeat", "SECONDS", "2", "interval asked of arm drivers; 3 missed drop a driver"},
      {"dashboard", "DIR", "",
       "the dashboard's files, served at / (default: ../share/springtune/dashboard beside "
       "springtuned, then dashboard/ beside it; `none`: serve none)"},
  };
}

std::string EnvName(const std::string& flag) {
  std::string name = "SPRINGTUNED_";
  for (char c : flag) name += c == '-' ? '_' : static_cast<char>(std::toupper(c));
  return name;
}

std::string Usage(const std::vector<Flag>& flags) {
  std::ostringstream out;
  out << "usage: springtuned [options]\n\nThe springtune daemon: HTTP/JSON API (server/API.md), "
         "durable job queue, solver worker processes.\n\noptions (each also from the "
         "environment variable shown):\n";
  for (const Flag& f : flags) {
    out << "  --" << f.name << " " << f.metavar << "\n      " << f.help;
    if (!f.value.empty()) out << " (default " << f.value << ")";
    out << "; $" << EnvName(f.name) << "\n";
  }
  out << "  --help, --version\n";
  return out.str();
}

[[noreturn]] void Die(const std::string& what) {
  std::cerr << "springtuned: " << what << "\n";
  std::exit(2);
}

long Integer(const std::map<std::string, std::string>& v, const std::string& name, long min,
             long max) {
  const std::string& text = v.at(name);
  try {
    std::size_t used = 0;
    const long n = std::stol(text, &used);
    if (used == text.size() && n >= min && n <= max) return n;
  } catch (const std::exception&) {
  }
  Die("--" + name + " must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) +
      "], not \"" + text + "\"");
}

double Seconds(const std::map<std::string, std::string>& v, const std::string& name) {
  const std::string& text = v.at(name);
  try {
    std::size_t used = 0;
    const double s = std::stod(text, &used);
    if (used == text.size() && s > 0 && s <= 86400 * 7) return s;
  } catch (const std::exception&) {
  }
  Die("--" + name + " must be a number of seconds in (0, 604800], not \"" + text + "\"");
}

// The dashboard: the folder --dashboard names (an error when it cannot be served), else the
// install's or the build tree's beside the executable, else none (a warning: the API runs on).
std::optional<StaticAssets> LoadDashboard(const std::string& flag) {
  std::string error;
  if (flag == "none") return std::nullopt;
  if (!flag.empty()) {
    auto assets = StaticAssets::Load(flag, &error);
    if (!assets) Die("--dashboard " + error);
    return assets;
  }
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path bin = self.parent_path();
    for (const fs::path& dir :
         {bin / ".." / "share" / "springtune" / "dashboard", bin / "dashboard"}) {
      if (!fs::exists(dir / "index.html", ec)) continue;
      auto assets = StaticAssets::Load(dir.string(), &error);
      if (assets) return assets;
      spdlog::warn("dashboard {}: {}", dir.string(), error);
    }
  }
  spdlog::warn("no dashboard found beside {}: / answers 404 (pass --dashboard DIR)",
               ec ? "springtuned" : self.string());
  return std::nullopt;
}

std::string DefaultWorker() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "springtune-worker" : (self.parent_path() / "springtune-worker").string();
}

// --max-connections as far as the descriptor limit allows: beyond the cap the daemon answers
// 503 at once, which takes a descriptor of its own; with none left accept fails (EMFILE) and a
// probe waits in the backlog instead (issue 18: 1024 descriptors, --max-connections 1024 and
// 1100 connections). The soft limit is raised to the hard one first; then the cap leaves a
// quarter of what is free for those answers, after what is open now (store, log, workers) and
// a margin for workers replaced and files the daemon opens later.
std::size_t ConnectionsTheDescriptorsAllow(std::size_t wanted) {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return wanted;
  if (limit.rlim_cur < limit.rlim_max) {
    rlimit raised = limit;
    raised.rlim_cur = limit.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
  }
  if (limit.rlim_cur == RLIM_INFINITY) return wanted;
  std::error_code ec;
  std::size_t open = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    ++open;
  }
  const std::size_t reserved = open + 16;
  const std::size_t free = limit.rlim_cur > reserved ? limit.rlim_cur - reserved : 0;
  const std::size_t allowed = std::max<std::size_t>(1, free * 3 / 4);
  if (allowed >= wanted) return wanted;
  spdlog::warn("--max-connections {} lowered to {}: the descriptor limit is {} ({} open)", wanted,
               allowed, static_cast<unsigned long long>(limit.rlim_cur), open);
  return allowed;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<Flag> flags = Flags();
  std::map<std::string, std::string> v;
  for (const Flag& f : flags) {
    const char* env = std::getenv(EnvName(f.name).c_str());
    v[f.name] = env ? env : f.value;
  }
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << Usage(flags);
      return 0;
    }
    if (arg == "--version") {
      std::cout << "springtuned " << SPRINGTUNE_VERSION << "\n";
      return 0;
    }
    std::string value;
    bool inline_value = false;
    if (const auto eq = arg.find('='); arg.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = arg.substr(eq + 1);
      arg = arg.substr(0, eq);
      inline_value = true;
    }
    const std::string name = arg.rfind("--", 0) == 0 ? arg.substr(2) : "";
    if (name.empty() || !v.count(name)) Die("unknown option \"" + arg + "\" (see --help)");
    if (!inline_value) {
      if (i + 1 >= argc) Die("--" + name + " needs a value");
      value = argv[++i];
    }
    v[name] = value;
  }

  // Signals are taken by sigwait in this thread only: block them before any thread starts
  // (the async logger's own thread, next, would otherwise take a SIGTERM and die of it).
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);  // a worker or peer gone is an error code, not a death
  ::signal(SIGXFSZ, SIG_IGN);  // so is a file-size limit: the store reports the failed write

  // Logs go to stderr: stdout carries the bound address for whoever started the daemon. An
  // async logger: a request's line is queued, never written by the I/O thread (when the queue
  // is full the oldest line is dropped rather than the thread made to wait).
  spdlog::init_thread_pool(8192, 1);
  auto logger = std::make_shared<spdlog::async_logger>(
      "springtuned", std::make_shared<spdlog::sinks::stderr_color_sink_mt>(), spdlog::thread_pool(),
      spdlog::async_overflow_policy::overrun_oldest);
  spdlog::set_default_logger(logger);
  // Destroyed last of main's locals: the queued lines are written out after every destructor
  // that may still log (a driver session closing, the pool stopping) has run.
  struct FlushLogAtExit {
    FlushLogAtExit() = default;
    FlushLogAtExit(const FlushLogAtExit&) = delete;
    FlushLogAtExit& operator=(const FlushLogAtExit&) = delete;
    ~FlushLogAtExit() { spdlog::shutdown(); }
  } flush_log_at_exit;
  const auto level = spdlog::level::from_str(v["log-level"]);
  if (level == spdlog::level::off && v["log-level"] != "off") {
    Die("--log-level must be trace, debug, info, warn, error or off, not \"" + v["log-level"] +
        "\"");
  }
  spdlog::set_level(level);
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %v");

  const std::string listen = v["listen"];
  const auto colon = listen.rfind(':');
  if (colon == std::string::npos) Die("--listen must be HOST:PORT, not \"" + listen + "\"");
  std::string host = listen.substr(0, colon);
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  if (host == "localhost") host = "127.0.0.1";
  v["port"] = listen.substr(colon + 1);
  const auto port = static_cast<unsigned short>(Integer(v, "port", 0, 65535));
  boost::system::error_code bad_host;
  const auto address = boost::asio::ip::make_address(host, bad_host);
  if (bad_host) Die("--listen: \"" + host + "\" is not an IP address");

  RouterConfig router_config;
  if (!v["tokens"].empty()) {
    std::ifstream in(v["tokens"]);
    if (!in) Die("--tokens " + v["tokens"] + ": cannot read the file");
    std::stringstream text;
    text << in.rdbuf();
    std::string error;
    router_config.tokens = TokenTable::Parse(text.str(), &error);
    if (!router_config.tokens) Die("--tokens " + v["tokens"] + ": " + error);
    if (router_config.tokens->size() == 0) Die("--tokens " + v["tokens"] + ": no tokens in it");
  } else if (!address.is_loopback()) {
    Die("refusing to serve " + listen +
        " without --tokens: an open daemon binds loopback only (127.0.0.1 or ::1)");
  }
  router_config.max_queued = static_cast<std::size_t>(Integer(v, "max-queued", 1, 100000000));
  const std::optional<StaticAssets> dashboard = LoadDashboard(v["dashboard"]);
  if (dashboard) {
    router_config.dashboard = &*dashboard;
    spdlog::info("dashboard: {} file(s), {} bytes from {}", dashboard->files(), dashboard->bytes(),
                 dashboard->root());
  }

  HttpServerOptions http_options;
  http_options.max_body = static_cast<std::size_t>(Integer(v, "max-body", 1024, 1L << 30));
  http_options.max_connections =
      static_cast<std::size_t>(Integer(v, "max-connections", 1, 1000000));
  http_options.read_timeout =
      std::chrono::milliseconds(static_cast<long>(Seconds(v, "read-timeout") * 1000));
  http_options.access_log_every = static_cast<int>(Integer(v, "access-log", 0, 1000000));
  const auto cache_bytes = static_cast<std::size_t>(Integer(v, "cache-mb", 0, 1L << 20)) << 20;

  WorkerPoolOptions pool_options;
  pool_options.workers = static_cast<int>(Integer(v, "workers", 0, 256));
  pool_options.job_timeout_s = Seconds(v, "job-timeout");
  pool_options.worker_binary = v["worker"].empty() ? DefaultWorker() : v["worker"];
  const int max_attempts = static_cast<int>(Integer(v, "max-attempts", 1, 100));
  const int io_threads = static_cast<int>(Integer(v, "io-threads", 1, 64));
  const double grace = Seconds(v, "grace");

  std::unique_ptr<JobStore> store;
  const std::string store_url = v["store"];
  const bool shared = !store_url.empty();
  std::string store_name;
  if (!shared) {
    try {
      fs::create_directories(v["data"]);
      store_name = fs::absolute(fs::path(v["data"]) / "springtune.db").string();
      store = OpenSqliteJobStore(store_name);
    } catch (const std::exception& e) {
      Die(std::string("--data ") + v["data"] + ": " + e.what());
    }
  } else {
    // The URL may carry a password: only its redacted form is ever printed.
    store_name = RedactedConninfo(store_url);
    if (store_url.rfind("postgres://", 0) != 0 && store_url.rfind("postgresql://", 0) != 0) {
      Die("--store must be a postgres:// or postgresql:// URL (or empty for SQLite under "
          "--data), not \"" +
          store_name + "\"");
    }
    const double lease = Seconds(v, "lease");
    if (lease < 1) Die("--lease must be at least 1 second, not \"" + v["lease"] + "\"");
    PostgresStoreOptions options;
    options.conninfo = store_url;
    options.lease = std::chrono::milliseconds(static_cast<long>(lease * 1000));
    options.max_attempts = max_attempts;
    // One connection for each thread that calls the store (the I/O threads, the worker slots),
    // bounded so that a few daemons stay well inside the server's max_connections (100).
    options.connections = std::clamp(io_threads + pool_options.workers, 2, 16);
    try {
      store = OpenPostgresJobStore(options);
    } catch (const std::exception& e) {
      Die("--store " + store_name + ": " + e.what());
    }
  }
  // Shared: only jobs whose daemon's lease ran out, never those another live daemon runs.
  const int requeued = store->RecoverInterrupted(max_attempts);
  if (requeued > 0) {
    spdlog::warn("{} job(s) were running when {} stopped: queued again", requeued,
                 shared ? "their daemon" : "the daemon last");
  }

  // A restart loses every driver connection: runs that were going on cannot report any more.
  const int aborted = store->AbortUnfinishedExecutions("the daemon restarted during the run");
  if (aborted > 0) spdlog::warn("{} execution(s) aborted: the daemon restarted", aborted);

  // Another daemon on a shared store may dispatch a job's execution unheard: its cached
  // document then lives a second at most.
  JobDocumentCache cache(cache_bytes,
                         shared ? std::chrono::milliseconds(1000) : std::chrono::milliseconds(0));
  if (cache_bytes > 0) router_config.cache = &cache;
  JobEvents events;
  Metrics metrics;
  DriverHubOptions hub_options;
  hub_options.heartbeat_s = Seconds(v, "heartbeat");
  hub_options.executions_changed = [&cache](const std::string& job) { cache.Invalidate(job); };
  DriverHub drivers(*store, hub_options);
  router_config.drivers = &drivers;
  WorkerPool pool(*store, events, metrics, pool_options);
  router_config.hooks.submitted = [&pool, &events](const std::string& id) {
    events.Publish(id, "state", JobEvents::StateData(id, "queued"));
    pool.Wake();
  };
  router_config.hooks.cancelled = [&pool, &events](const std::string& id) {
    spdlog::info("job {} cancelled", id);
    pool.Cancel(id);
    events.Publish(id, "state", JobEvents::StateData(id, "cancelled"));
  };
  router_config.hooks.metrics = [&metrics, &store, &pool] {
    return metrics.Render(*store, pool.size(), pool.store_health().state().ok);
  };
  router_config.hooks.workers = [&pool] { return pool.size(); };
  router_config.hooks.store_health = [&pool] { return pool.store_health().state(); };
  Router router(*store, std::move(router_config));
  const bool open = !v["tokens"].empty() ? false : true;

  std::string error;
  if (!pool.Start(&error)) Die("the worker pool cannot start: " + error);
  http_options.max_connections = ConnectionsTheDescriptorsAllow(http_options.max_connections);
  HttpServer server(http_options, router, events, metrics, &drivers);
  std::string bound;
  try {
    bound = server.Listen(host, port);
  } catch (const std::exception& e) {
    pool.Stop(std::chrono::milliseconds(0));
    Die(e.what());
  }
  server.Run(io_threads);
  if (open) spdlog::warn("no --tokens: the daemon runs open (loopback only)");
  spdlog::info("springtuned {} on http://{} with {} worker(s), store {}", SPRINGTUNE_VERSION, bound,
               pool.size(), store_name);
  std::cout << "springtuned listening on http://" << bound << std::endl;

  int sig = 0;
  sigwait(&stop_signals, &sig);
  spdlog::info("signal {}: draining; running solves get {} s", sig, grace);
  router.SetDraining(true);
  server.StopAccepting();
  pool.Stop(std::chrono::milliseconds(static_cast<long>(grace * 1000)));
  server.Stop();
  spdlog::info("stopped; {} job(s) queued for the next start", store->Count(JobState::kQueued));
  return 0;
}
