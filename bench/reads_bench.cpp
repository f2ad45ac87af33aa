// The daemon's reads beside nginx (issue 17): the same bytes served by springtuned and by
// Debian's nginx (nginx-light, 2 workers, access log off, sendfile on) from a file, in one run,
// the two taking turns, so that the VM's wandering speed shows in both.
//   GET /v1/jobs/{id} of a succeeded Table III optimize job (examples/table3_sea_j2_optimize.json)
//     against nginx serving that very document from a file; the same with Accept-Encoding: gzip
//     against nginx's gzip_static serving springtuned's own gzip bytes;
//   GET /healthz against nginx serving a file of its bytes;
//   GET /v1/jobs (a page of 50, the default) on its own (target >= 10,000 req/s).
// Each is wrk -t2 -c64 for --seconds, --rounds times; the summary quotes the median with the
// p10-p90 of the rounds, and the median of the per-round ratios springtuned / nginx (target
// >= 0.5), and springtuned's CPU per request (/proc). springtuned runs with --access-log 0 and
// --workers 1 (idle once the jobs are done), on SQLite under a temporary folder, or on the
// PostgreSQL database --store names.
//
// Usage: bench_reads [--seconds S] [--rounds R] [--store postgres://...] [--quick]
//   --quick  2 s a run, 2 rounds
// Run it pinned and niced on a shared machine: taskset -c 0,1 nice -n 5 build/bench/bench_reads
// The exit status is 0 when it ran, PASS or MISS (a benchmark reports, it does not judge); 1
// when it could not run, 2 on a bad argument.
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.hpp"
#include "process_cpu.hpp"
#include "springtune/client/client.hpp"
#include "wrk.hpp"

#ifndef SPRINGTUNE_SOURCE_DIR
#define SPRINGTUNE_SOURCE_DIR "."
#endif
#ifndef SPRINGTUNE_NGINX
#define SPRINGTUNE_NGINX "/usr/sbin/nginx"
#endif

namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;
namespace client = springtune::client;
namespace fs = std::filesystem;
using nlohmann::json;
using springtune::bench::ProcessCpuSeconds;
using springtune::bench::RunWrk;
using springtune::bench::WrkRun;
using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;

struct Options {
  int seconds = 5;
  int rounds = 3;
  std::string store;  // empty: SQLite
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  if (!out) throw std::runtime_error("cannot write " + path);
  chmod(path.c_str(), 0644);  // nginx's workers run as nobody when the bench runs as root
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double x = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(x));
  const std::size_t k = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[k] - v[i]);
}

// "http://127.0.0.1:PORT" -> PORT.
std::string PortOf(const std::string& url) { return url.substr(url.rfind(':') + 1); }

// One GET over a fresh connection: the status and the body's bytes as sent.
std::pair<int, std::string> RawGet(const std::string& port, const std::string& target,
                                   const std::string& accept_encoding = "") {
  net::io_context ioc;
  beast::tcp_stream stream(ioc);
  stream.expires_after(std::chrono::seconds(10));
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"),
                                        static_cast<unsigned short>(std::stoi(port))));
  http::request<http::empty_body> req(http::verb::get, target, 11);
  req.set(http::field::host, "127.0.0.1");
  if (!accept_encoding.empty()) req.set(http::field::accept_encoding, accept_encoding);
  http::write(stream, req);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 << 20);
  http::read(stream, buffer, parser);
  beast::error_code ignored;
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
  return {static_cast<int>(parser.get().result_int()), parser.get().body()};
}

unsigned short FreePort() {
  net::io_context ioc;
  net::ip::tcp::acceptor a(ioc, {net::ip::make_address("127.0.0.1"), 0});
  return a.local_endpoint().port();
}

// nginx on 127.0.0.1 serving `root`, with a temporary configuration: 2 workers, access log off,
// sendfile, gzip_static (so that a .gz beside a file is served to clients that take gzip).
class Nginx {
 public:
  Nginx(const std::string& dir, const std::string& root) {
    port_ = std::to_string(FreePort());
    const std::string conf = dir + "/nginx.conf";
    std::ostringstream c;
    c << "daemon off;\nworker_processes 2;\npid " << dir << "/nginx.pid;\nerror_log " << dir
      << "/error.log warn;\nevents { worker_connections 1024; }\nhttp {\n  access_log off;\n"
      << "  client_body_temp_path " << dir << "/body;\n  proxy_temp_path " << dir << "/proxy;\n"
      << "  fastcgi_temp_path " << dir << "/fastcgi;\n  uwsgi_temp_path " << dir << "/uwsgi;\n"
      << "  scgi_temp_path " << dir << "/scgi;\n  types { application/json json; }\n"
      << "  default_type application/json;\n  sendfile on;\n  tcp_nopush on;\n"
      << "  keepalive_requests 1000000;\n  gzip_static on;\n  gzip_vary on;\n"
      << "  server { listen 127.0.0.1:" << port_ << "; root " << root << "; }\n}\n";
    WriteFile(conf, c.str());
    pid_ = fork();
    if (pid_ == 0) {
      const std::string error_log = dir + "/error.log";
      execl(SPRINGTUNE_NGINX, SPRINGTUNE_NGINX, "-p", dir.c_str(), "-c", conf.c_str(), "-e",
            error_log.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 100; ++i) {  // up to 5 s for it to listen
      try {
        RawGet(port_, "/");
        return;
      } catch (const std::exception&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    Stop();
    throw std::runtime_error(std::string(SPRINGTUNE_NGINX) + " did not start; its log:\n" +
                             ReadFile(dir + "/error.log"));
  }
  ~Nginx() { Stop(); }
  Nginx(const Nginx&) = delete;
  Nginx& operator=(const Nginx&) = delete;
  std::string url() const { return "http://127.0.0.1:" + port_; }
  const std::string& port() const { return port_; }

 private:
  void Stop() {
    if (pid_ <= 0) return;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  std::string port_;
  pid_t pid_ = -1;
};

client::Client MakeClient(const std::string& url) {
  client::ClientOptions options;
  options.server = url;
  auto made = client::Client::Create(options);
  if (!made) throw std::runtime_error("client for " + url + ": " + made.error().message);
  return std::move(made).value();
}

// Waits (up to 10 minutes) until every job is final; throws unless all succeeded.
void WaitSucceeded(client::Client& c, const std::vector<std::string>& ids) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(10);
  for (const std::string& id : ids) {
    while (true) {
      auto job = c.GetJob(id);
      if (!job) throw std::runtime_error("GET /v1/jobs/" + id + ": " + job.error().message);
      const std::string status = job->value("status", "");
      if (status == "succeeded") break;
      if (client::IsFinalStatus(status)) {
        std::string why = "job ";
        why.append(id).append(" ended ").append(status);
        throw std::runtime_error(why);
      }
      if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("jobs too slow");
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
}

struct Series {
  std::vector<double> rate;        // req/s per round
  std::vector<double> us_per_req;  // springtuned's CPU per request (empty for nginx)
  long not_2xx = 0;
  std::string errors;
};

void Record(Series* s, const WrkRun& w, double cpu_s) {
  s->rate.push_back(w.requests_per_s);
  if (cpu_s >= 0 && w.requests > 0) {
    s->us_per_req.push_back(1e6 * cpu_s / static_cast<double>(w.requests));
  }
  s->not_2xx += w.non_2xx;
  if (!w.socket_errors.empty()) s->errors = w.socket_errors;
}

std::string Spread(const std::vector<double>& v, const char* format) {
  char text[96];
  const std::string f = std::string(format) + " (" + format + "-" + format + ")";
  std::snprintf(text, sizeof text, f.c_str(), Percentile(v, 0.5), Percentile(v, 0.1),
                Percentile(v, 0.9));
  return text;
}

int Run(const Options& options) {
  if (access(SPRINGTUNE_WRK, X_OK) != 0 || access(SPRINGTUNE_NGINX, X_OK) != 0) {
    std::printf(
        "bench_reads: needs %s and %s (apt-get install wrk nginx-light; "
        "scripts/setup.sh installs them)\n",
        SPRINGTUNE_WRK, SPRINGTUNE_NGINX);
    return 1;
  }
  const std::string dir = MakeTempDir("bench-reads");
  chmod(dir.c_str(), 0755);
  const std::string www = dir + "/www";
  fs::create_directories(www);
  chmod(www.c_str(), 0755);
  DaemonProcess daemon(dir);
  std::vector<std::string> args = {"--workers", "1", "--access-log", "0", "--log-level", "warn"};
  if (!options.store.empty()) args.insert(args.end(), {"--store", options.store});
  const std::string url = daemon.Start(args);
  client::Client c = MakeClient(url);
  const std::string examples = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/";

  std::printf(
      "springtuned's reads beside nginx (issue 17): wrk -t2 -c64 -d%ds, %d rounds, "
      "store %s\n",
      options.seconds, options.rounds, options.store.empty() ? "SQLite" : "PostgreSQL");
  auto big = c.Submit(ReadFile(examples + "table3_sea_j2_optimize.json"));
  if (!big) throw std::runtime_error("POST /v1/jobs: " + big.error().message);
  std::vector<std::string> page;
  const std::string small = ReadFile(examples + "table2_sea_j2.json");
  for (int i = 0; i < 50; ++i) {
    auto s = c.Submit(small);
    if (!s) throw std::runtime_error("POST /v1/jobs: " + s.error().message);
    page.push_back(s->id);
  }
  WaitSucceeded(c, page);
  WaitSucceeded(c, {big->id});

  const std::string port = PortOf(url);
  const std::string job_target = "/v1/jobs/" + big->id;
  const auto [job_status, job_bytes] = RawGet(port, job_target);
  const auto [gz_status, gz_bytes] = RawGet(port, job_target, "gzip");
  const auto [health_status, health_bytes] = RawGet(port, "/healthz");
  if (job_status != 200 || gz_status != 200 || health_status != 200) {
    throw std::runtime_error("springtuned did not answer 200 to the reads");
  }
  WriteFile(www + "/job.json", job_bytes);
  WriteFile(www + "/job.json.gz", gz_bytes);
  WriteFile(www + "/healthz.json", health_bytes);
  Nginx nginx(dir, www);
  if (RawGet(nginx.port(), "/job.json").second != job_bytes) {
    throw std::runtime_error("nginx does not serve the document's bytes");
  }
  std::printf("job %s: document %zu bytes (gzip %zu); /healthz %zu bytes; daemon pid %d\n",
              big->id.c_str(), job_bytes.size(), gz_bytes.size(), health_bytes.size(),
              static_cast<int>(daemon.pid()));

  struct Pair {
    const char* label;
    std::string ours, theirs;  // targets
    std::string wrk_options;
    bool has_peer;
  };
  const std::vector<Pair> pairs = {
      {"GET /v1/jobs/{id}", url + job_target, nginx.url() + "/job.json", "", true},
      {"GET /v1/jobs/{id} gzip", url + job_target, nginx.url() + "/job.json",
       "-H 'Accept-Encoding: gzip'", true},
      {"GET /healthz", url + "/healthz", nginx.url() + "/healthz.json", "", true},
      {"GET /v1/jobs (50)", url + "/v1/jobs", "", "", false},
  };
  std::map<std::string, Series> ours, theirs;
  std::map<std::string, std::vector<double>> ratios;
  std::printf("%-5s %-24s %12s %12s %8s %12s\n", "round", "request", "springtuned", "nginx",
              "ratio", "us/req ours");
  for (int round = 1; round <= options.rounds; ++round) {
    for (const Pair& p : pairs) {
      const double cpu0 = ProcessCpuSeconds(daemon.pid());
      const WrkRun a = RunWrk(p.ours, options.seconds, p.wrk_options);
      const double cpu = ProcessCpuSeconds(daemon.pid()) - cpu0;
      Record(&ours[p.label], a, cpu);
      double b_rate = std::nan("");
      if (p.has_peer) {
        const WrkRun b = RunWrk(p.theirs, options.seconds, p.wrk_options);
        Record(&theirs[p.label], b, -1);
        b_rate = b.requests_per_s;
        ratios[p.label].push_back(a.requests_per_s / b.requests_per_s);
      }
      std::printf("%-5d %-24s %12.0f %12.0f %8.2f %12.1f\n", round, p.label, a.requests_per_s,
                  b_rate, a.requests_per_s / b_rate,
                  a.requests > 0 ? 1e6 * cpu / static_cast<double>(a.requests) : 0.0);
      std::fflush(stdout);
    }
  }

  std::printf("\nsummary: median (p10-p90) of %d rounds\n%-24s %-26s %-26s %-22s %-16s %s\n",
              options.rounds, "request", "springtuned req/s", "nginx req/s", "ratio", "target",
              "us CPU/req");
  for (const Pair& p : pairs) {
    const Series& a = ours[p.label];
    std::string target;
    if (p.has_peer) {
      target = Percentile(ratios[p.label], 0.5) >= 0.5 ? ">= 0.5x PASS" : ">= 0.5x MISS";
    } else {
      target = Percentile(a.rate, 0.5) >= 10000 ? ">= 10000 PASS" : ">= 10000 MISS";
    }
    std::printf("%-24s %-26s %-26s %-22s %-16s %s\n", p.label, Spread(a.rate, "%.0f").c_str(),
                p.has_peer ? Spread(theirs[p.label].rate, "%.0f").c_str() : "-",
                p.has_peer ? Spread(ratios[p.label], "%.2f").c_str() : "-", target.c_str(),
                Spread(a.us_per_req, "%.1f").c_str());
    if (a.not_2xx != 0) std::printf("  springtuned: %ld answers not 2xx\n", a.not_2xx);
    if (!a.errors.empty()) std::printf("  springtuned: %s\n", a.errors.c_str());
  }
  daemon.Terminate();
  std::error_code ignored;
  fs::remove_all(dir, ignored);
  return 0;
}

int Usage(const std::string& why) {
  std::fprintf(stderr,
               "bench_reads: %s\nusage: bench_reads [--seconds S] [--rounds R] "
               "[--store postgres://...] [--quick]\n",
               why.c_str());
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto number = [&](int min, int max) {
      if (i + 1 >= argc) return -1;
      const int n = std::atoi(argv[++i]);
      return n >= min && n <= max ? n : -1;
    };
    if (arg == "--quick") {
      options.seconds = 2;
      options.rounds = 2;
    } else if (arg == "--seconds") {
      options.seconds = number(1, 3600);
      if (options.seconds < 0) return Usage("--seconds takes an integer in [1, 3600]");
    } else if (arg == "--rounds") {
      options.rounds = number(1, 100);
      if (options.rounds < 0) return Usage("--rounds takes an integer in [1, 100]");
    } else if (arg == "--store" && i + 1 < argc) {
      options.store = argv[++i];
    } else {
      return Usage("unknown argument " + arg);
    }
  }
  try {
    return Run(options);
  } catch (const std::exception& e) {
    std::printf("bench_reads could not run: %s\n", e.what());
    return 1;
  }
}
