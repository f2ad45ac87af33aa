// The daemon end to end (issue 4, "Benchmark"): starts the real springtuned on 127.0.0.1:0 with
// a fresh store per part (tests/server/daemon_process.hpp) and drives it through the client
// library over loopback, as the lab's tools do.
//   (a) GET /v1/jobs/{id} of a succeeded stiffness-only job (examples/table2_sea_j2.json) with
//       wrk, 2 threads, 64 connections, 10 s; the daemon runs at --log-level warn, since a log
//       line per request would measure the logger. GET /healthz on the same daemon (a tiny
//       answer) is printed beside it for reference, and the daemon's CPU per request.
//   (b) ~200 sequential stiffness-only jobs: the time from just before POST until the client
//       sees `succeeded` on the event stream (Watch right after the submit; its first event is
//       the current state, so nothing is missed), minus the worker's solve time (the result's
//       solver.time_ms). Median and p90, and where the overhead goes by the daemon's own
//       created/started/finished stamps (whole ms).
//   (c) Table III optimize jobs (examples/table3_sea_j2_optimize.json) per second with
//       --workers 1 and with --workers 2: one warm-up job per worker, then rounds of 40
//       submitted at once, each timed until the last is seen succeeded; the two daemons take
//       turns (3 rounds each, the median counts), with their own and their workers' CPU per job.
//   (d) the daemon's VmRSS (/proc/PID/status) idle after start and after 250, 500 and 1,000
//       finished stiffness-only jobs (submitted in batches of 50, each waited for).
//   (e) issue 17: 1,000 watchers of GET /v1/events (one epoll thread, sse_watchers.hpp) held
//       for 60 s while a stiffness-only job is submitted every second: each watcher must see
//       every job go queued, running, succeeded; the daemon's VmRSS growth while they are held
//       (<= 20 MB) and its descriptors after they close (none left behind).
//   (f) issue 17: a 10-minute soak, wrk -t2 -c64 with a script mixing GETs of two finished
//       jobs, of the list and of /healthz with a submit every 500th request: no answer other
//       than 2xx/3xx and no socket error, VmRSS sampled every 30 s flat within 5 % (the mean of
//       the last fifth against the second fifth; the first is the warm-up).
// Targets on the 2-core VM: >= 20,000 requests/s; median overhead < 5 ms; 2 workers >= 1.8x of
// 1; < 50 MB resident and flat (growth below 5 KB per job, where a result kept in memory would
// be ~75 KB). wrk and the client share the machine with the daemon, so (a) and (b) measure the
// pair; that is the configuration of the issue. Anything else running shows in every figure:
// the summary prints the load average as each part started.
//
// Usage: bench_daemon [--quick] [--only a,b,c,d,e,f] [--keep]
//   (default: a to d, under a minute; e takes ~70 s and f 10 minutes: ask for them)
//   --quick  fewer jobs (50 in b, one round of 10 in c, checkpoints 50/100/200 in d), 3 s of wrk,
//            200 watchers for 10 s in e, 30 s of soak in f
//   --keep   keep each part's data folder (store and springtuned.log) and print where it is
// The exit status is 0 when every selected part ran, MISS or not: a benchmark reports, it does
// not judge. It is 1 when a part could not run (the summary says why), 2 on a bad argument.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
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
#include "sse_watchers.hpp"
#include "wrk.hpp"

#ifndef SPRINGTUNE_SOURCE_DIR
#define SPRINGTUNE_SOURCE_DIR "."
#endif
#ifndef SPRINGTUNE_WRK
#define SPRINGTUNE_WRK "/usr/bin/wrk"
#endif

namespace {

namespace client = springtune::client;
namespace fs = std::filesystem;
using nlohmann::json;
using springtune::testing::DaemonProcess;
using springtune::testing::MakeTempDir;
using Clock = std::chrono::steady_clock;
using springtune::bench::PrintWrk;
using springtune::bench::ProcessCpuSeconds;
using springtune::bench::RunWrk;
using springtune::bench::WrkRun;

// Something a part needed did not work (no wrk, a failed job, ...): the part could not run.
class BenchError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Options {
  bool quick = false;
  bool keep = false;
  std::string parts = "abcd";
};

// One line of the summary.
struct Figure {
  char part;
  std::string what;
  std::string value;
  std::string target;
  std::string verdict;  // PASS, MISS or ERROR
};

std::string Format(const char* format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double UnixMs() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// Linear-interpolation percentile of unsorted values.
double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double x = p * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(x));
  const std::size_t k = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[k] - v[i]);
}

std::string Example(const std::string& name) {
  const std::string path = std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name;
  std::ifstream in(path);
  if (!in) throw BenchError("cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string Describe(const client::ClientError& e) {
  return e.code + (e.http_status ? " (HTTP " + std::to_string(e.http_status) + ")" : "") + ": " +
         e.message;
}

// A /proc/PID/status field in kB (VmRSS, VmHWM); -1 when it cannot be read.
long StatusKb(pid_t pid, const std::string& field) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::atol(line.c_str() + field.size() + 1);
  }
  return -1;
}

double KbToMb(long kb) { return static_cast<double>(kb) * 1024.0 / 1e6; }

// The 1-minute load average: other work on the machine shows up in every figure here.
std::string LoadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string one;
  in >> one;
  return one.empty() ? "?" : one;
}

// springtuned with its own data folder, and a client of it. SIGTERM and the folder removed on
// scope exit.
class Daemon {
 public:
  Daemon(const std::string& tag, const std::vector<std::string>& args, bool keep)
      : data_(MakeTempDir("bench-" + tag)), process_(data_), keep_(keep) {
    try {
      url_ = process_.Start(args);  // its message carries the daemon's log
    } catch (...) {
      RemoveData();
      throw;
    }
    client::ClientOptions options;
    options.server = url_;
    auto made = client::Client::Create(options);
    if (!made) throw BenchError("client for " + url_ + ": " + Describe(made.error()));
    client_.emplace(std::move(made).value());
  }
  ~Daemon() {
    client_.reset();
    process_.Terminate();
    if (keep_) {
      std::printf("  (kept %s: the store and springtuned.log)\n", data_.c_str());
    } else {
      RemoveData();
    }
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  client::Client& client() { return *client_; }
  const std::string& url() const { return url_; }
  pid_t pid() const { return process_.pid(); }
  long RssKb() const { return StatusKb(pid(), "VmRSS"); }
  double CpuSeconds() const { return ProcessCpuSeconds(pid()); }
  double WorkersCpuSeconds() const {
    double total = 0.0;
    for (const pid_t w : process_.Workers()) total += ProcessCpuSeconds(w);
    return total;
  }
  long WorkersRssKb() const {
    long total = 0;
    for (const pid_t w : process_.Workers()) total += std::max(0L, StatusKb(w, "VmRSS"));
    return total;
  }

 private:
  void RemoveData() const {
    std::error_code ignored;
    fs::remove_all(data_, ignored);
  }

  std::string data_;
  DaemonProcess process_;
  bool keep_;
  std::string url_;
  std::optional<client::Client> client_;
};

std::string SubmitOrThrow(client::Client& c, const std::string& task) {
  auto submitted = c.Submit(task);
  if (!submitted) throw BenchError("POST /v1/jobs: " + Describe(submitted.error()));
  return submitted->id;
}

// Follows the job's event stream until its final state; `first` (if given) gets the moment the
// first event came, the return value the moment the final state did.
Clock::time_point WaitFinal(client::Client& c, const std::string& id,
                            Clock::time_point* first = nullptr) {
  std::string status;
  Clock::time_point seen{};
  bool any = false;
  const auto watched = c.Watch(id, [&](const std::string& event, const json& data) {
    if (!any && first != nullptr) *first = Clock::now();
    any = true;
    if (event != "state" || !data.is_object()) return true;
    status = data.value("status", "");
    if (!client::IsFinalStatus(status)) return true;
    seen = Clock::now();
    return false;
  });
  if (!watched) throw BenchError("watching job " + id + ": " + Describe(watched.error()));
  if (status != "succeeded") {
    throw BenchError("job " + id + " ended " + (status.empty() ? "without a final state" : status));
  }
  return seen;
}

// The result of a job known to have succeeded.
json ResultOrThrow(client::Client& c, const std::string& id, json* document = nullptr) {
  auto got = c.Result(id);
  if (!got) throw BenchError("GET /v1/jobs/" + id + ": " + Describe(got.error()));
  if (got->status != "succeeded") throw BenchError("job " + id + " is " + got->status);
  if (document != nullptr) *document = got->document;
  return got->result;
}

double SolveMs(const json& result) {
  const json& solver = result.at("solver");
  return solver.at("time_ms").get<double>();
}

// Submits `count` copies of the task at once, then waits for each; the wall time from the first
// POST until the last job is seen succeeded. `ids` (if given) gets the jobs.
double RunBatch(client::Client& c, const std::string& task, int count,
                std::vector<std::string>* ids = nullptr) {
  const auto t0 = Clock::now();
  std::vector<std::string> submitted;
  submitted.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) submitted.push_back(SubmitOrThrow(c, task));
  Clock::time_point last = t0;
  for (const std::string& id : submitted) last = std::max(last, WaitFinal(c, id));
  if (ids != nullptr) *ids = std::move(submitted);
  return Ms(last - t0);
}

// --- (a) wrk -------------------------------------------------------------------------------

void RequireWrk() {
  if (access(SPRINGTUNE_WRK, X_OK) != 0) {
    throw BenchError(std::string(SPRINGTUNE_WRK) +
                     " is missing: apt-get install -y wrk (scripts/setup.sh installs it)");
  }
}

void PartA(const Options& options, std::vector<Figure>* figures) {
  RequireWrk();
  const int seconds = options.quick ? 3 : 10;
  std::printf(
      "\n(a) GET /v1/jobs/{id} throughput: wrk -t2 -c64 -d%ds --latency, springtuned "
      "--log-level warn --workers 1\n",
      seconds);
  Daemon daemon("a", {"--log-level", "warn", "--workers", "1"}, options.keep);
  const std::string id = SubmitOrThrow(daemon.client(), Example("table2_sea_j2.json"));
  WaitFinal(daemon.client(), id);
  auto document = daemon.client().GetJob(id);
  if (!document) throw BenchError("GET /v1/jobs/" + id + ": " + Describe(document.error()));
  std::printf("job %s (table2_sea_j2.json, succeeded), job document ~%zu bytes\n", id.c_str(),
              document->dump().size());
  std::printf("%-22s %10s %8s %8s %8s %8s %8s %9s %10s\n", "target", "req/s", "avg_ms", "p50_ms",
              "p75_ms", "p90_ms", "p99_ms", "max_ms", "requests");
  const double cpu0 = daemon.CpuSeconds();
  const WrkRun job = RunWrk(daemon.url() + "/v1/jobs/" + id, seconds);
  const double cpu = daemon.CpuSeconds() - cpu0;
  PrintWrk("GET /v1/jobs/{id}", job);
  const WrkRun health = RunWrk(daemon.url() + "/healthz", std::min(seconds, 3));
  PrintWrk("GET /healthz (ref.)", health);
  std::printf("springtuned CPU during the GET /v1/jobs/{id} run: %.2f cores, %.0f us per request\n",
              cpu / seconds,
              job.requests > 0 ? 1e6 * cpu / static_cast<double>(job.requests) : 0.0);
  if (job.non_2xx != 0) throw BenchError("wrk saw answers other than 200 from GET /v1/jobs/{id}");
  figures->push_back({'a', "GET /v1/jobs/{id} req/s", Format("%.0f", job.requests_per_s),
                      ">= 20000", job.requests_per_s >= 20000.0 ? "PASS" : "MISS"});
}

// --- (b) submit-to-succeeded overhead ------------------------------------------------------

void PartB(const Options& options, std::vector<Figure>* figures) {
  const int warmup = 5;
  const int jobs = options.quick ? 50 : 200;
  std::printf(
      "\n(b) submit -> succeeded of %d sequential stiffness-only jobs "
      "(table2_sea_j2.json, after %d warm-up jobs), springtuned --workers 1, log level "
      "info\n",
      jobs, warmup);
  Daemon daemon("b", {"--workers", "1"}, options.keep);
  const std::string task = Example("table2_sea_j2.json");
  std::vector<double> latency, solve, overhead, post, first_event, queued, worker, notify;
  double cpu0 = 0.0;
  for (int i = 0; i < warmup + jobs; ++i) {
    const double wall0 = UnixMs();
    const auto t0 = Clock::now();
    const std::string id = SubmitOrThrow(daemon.client(), task);
    const auto t_post = Clock::now();
    Clock::time_point t_first{};
    const auto t_seen = WaitFinal(daemon.client(), id, &t_first);
    const double wall_seen = wall0 + Ms(t_seen - t0);
    json doc;
    const double solve_ms = SolveMs(ResultOrThrow(daemon.client(), id, &doc));
    if (i + 1 == warmup) cpu0 = daemon.CpuSeconds();
    if (i < warmup) continue;
    const auto created = doc.at("created_ms").get<double>();
    const auto started = doc.at("started_ms").get<double>();
    const auto finished = doc.at("finished_ms").get<double>();
    latency.push_back(Ms(t_seen - t0));
    solve.push_back(solve_ms);
    overhead.push_back(latency.back() - solve_ms);
    post.push_back(Ms(t_post - t0));
    first_event.push_back(Ms(t_first - t_post));
    queued.push_back(started - created);
    worker.push_back(finished - started - solve_ms);
    notify.push_back(wall_seen - finished);
  }
  std::printf("%-44s %9s %9s %9s %9s\n", "ms", "p10", "median", "p90", "max");
  const auto row = [](const char* name, const std::vector<double>& v) {
    std::printf("%-44s %9.2f %9.2f %9.2f %9.2f\n", name, Percentile(v, 0.1), Percentile(v, 0.5),
                Percentile(v, 0.9), Percentile(v, 1.0));
  };
  row("latency: before POST -> `succeeded` seen", latency);
  row("solve (result solver.time_ms)", solve);
  row("overhead = latency - solve", overhead);
  std::printf("where the overhead goes (daemon stamps are whole ms):\n");
  row("  POST answered (202)", post);
  row("  202 -> first event of the stream", first_event);
  row("  created_ms -> started_ms (queue, claim)", queued);
  row("  started_ms -> finished_ms, minus solve", worker);
  row("  finished_ms -> `succeeded` seen", notify);
  std::printf("springtuned CPU per job (its threads, not the worker's): %.2f ms\n",
              1e3 * (daemon.CpuSeconds() - cpu0) / jobs);
  const double median = Percentile(overhead, 0.5);
  figures->push_back(
      {'b', "median overhead ms", Format("%.2f", median), "< 5", median < 5.0 ? "PASS" : "MISS"});
}

// --- (c) Table III jobs per second ---------------------------------------------------------

void PartC(const Options& options, std::vector<Figure>* figures) {
  const int jobs = options.quick ? 10 : 40;
  const int rounds = options.quick ? 1 : 3;
  std::printf(
      "\n(c) Table III optimize jobs (table3_sea_j2_optimize.json): rounds of %d submitted at "
      "once, after one warm-up job per worker; the two daemons run side by side and take turns, "
      "%d round(s) each, so that a burst of other load hits both alike\n",
      jobs, rounds);
  const std::string task = Example("table3_sea_j2_optimize.json");
  std::vector<std::unique_ptr<Daemon>> daemons;
  for (int workers = 1; workers <= 2; ++workers) {
    daemons.push_back(std::make_unique<Daemon>(
        "c" + std::to_string(workers),
        std::vector<std::string>{"--workers", std::to_string(workers)}, options.keep));
    RunBatch(daemons.back()->client(), task, workers);
  }
  std::printf("%-8s %5s %8s %8s %14s %12s %17s %17s\n", "workers", "round", "wall_s", "jobs/s",
              "mean_solve_ms", "worker_busy", "daemon_cpu_ms/job", "worker_cpu_ms/job");
  std::vector<double> rates[2];
  for (int round = 1; round <= rounds; ++round) {
    for (int workers = 1; workers <= 2; ++workers) {
      Daemon& daemon = *daemons[static_cast<std::size_t>(workers - 1)];
      std::vector<std::string> ids;
      const double cpu0 = daemon.CpuSeconds();
      const double worker_cpu0 = daemon.WorkersCpuSeconds();
      const double wall_ms = RunBatch(daemon.client(), task, jobs, &ids);
      const double cpu_ms = 1e3 * (daemon.CpuSeconds() - cpu0) / jobs;
      const double worker_cpu_ms = 1e3 * (daemon.WorkersCpuSeconds() - worker_cpu0) / jobs;
      double solve_ms = 0.0;
      for (const std::string& id : ids) solve_ms += SolveMs(ResultOrThrow(daemon.client(), id));
      rates[workers - 1].push_back(1000.0 * jobs / wall_ms);
      // The share of the workers' time spent solving: 1 means they never waited for work.
      const double busy = solve_ms / (workers * wall_ms);
      std::printf("%-8d %5d %8.3f %8.2f %14.1f %12.2f %17.1f %17.1f\n", workers, round,
                  wall_ms / 1000.0, rates[workers - 1].back(), solve_ms / jobs, busy, cpu_ms,
                  worker_cpu_ms);
    }
  }
  daemons.clear();
  const double one = Percentile(rates[0], 0.5);
  const double two = Percentile(rates[1], 0.5);
  const double ratio = two / one;
  std::printf("median jobs/s: %.2f with 1 worker, %.2f with 2; ratio %.2f\n", one, two, ratio);
  figures->push_back({'c', "Table III jobs/s, 1 worker", Format("%.2f", one), "-", "-"});
  figures->push_back({'c', "Table III jobs/s, 2 workers", Format("%.2f", two), "-", "-"});
  figures->push_back({'c', "ratio 2 / 1 workers", Format("%.2f", ratio), ">= 1.8",
                      ratio >= 1.8 ? "PASS" : "MISS"});
}

// --- (d) resident memory -------------------------------------------------------------------

void PartD(const Options& options, std::vector<Figure>* figures) {
  const std::vector<int> checkpoints =
      options.quick ? std::vector<int>{50, 100, 200} : std::vector<int>{250, 500, 1000};
  const int batch = 50;
  std::printf(
      "\n(d) springtuned VmRSS idle and after finished stiffness-only jobs "
      "(table2_sea_j2.json, output.samples 256, batches of %d), default workers and log "
      "level\n",
      batch);
  Daemon daemon("d", {}, options.keep);
  const std::string task = Example("table2_sea_j2.json");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const long idle = daemon.RssKb();
  if (idle < 0) throw BenchError("cannot read VmRSS of springtuned");
  std::printf("%-10s %12s %14s %16s\n", "jobs", "VmRSS_MB", "vs_idle_MB", "workers_RSS_MB");
  std::printf("%-10s %12.1f %14s %16.1f\n", "idle", KbToMb(idle), "-",
              KbToMb(daemon.WorkersRssKb()));
  int done = 0;
  std::vector<long> rss;
  for (const int checkpoint : checkpoints) {
    while (done < checkpoint) {
      const int n = std::min(batch, checkpoint - done);
      RunBatch(daemon.client(), task, n);
      done += n;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    rss.push_back(daemon.RssKb());
    std::printf("%-10d %12.1f %14.1f %16.1f\n", checkpoint, KbToMb(rss.back()),
                KbToMb(rss.back() - idle), KbToMb(daemon.WorkersRssKb()));
  }
  const long peak = StatusKb(daemon.pid(), "VmHWM");
  std::printf("peak (VmHWM) %.1f MB; MB = 10^6 bytes\n", KbToMb(peak));
  const double largest = KbToMb(std::max(peak, *std::max_element(rss.begin(), rss.end())));
  const double per_job_kb = static_cast<double>(rss.back() - rss.front()) * 1.024 /
                            (checkpoints.back() - checkpoints.front());
  figures->push_back(
      {'d', "VmRSS peak MB", Format("%.1f", largest), "< 50", largest < 50.0 ? "PASS" : "MISS"});
  figures->push_back({'d',
                      "VmRSS growth KB/job, " + std::to_string(checkpoints.front()) + "->" +
                          std::to_string(checkpoints.back()),
                      Format("%.2f", per_job_kb), "< 5 (flat)",
                      per_job_kb < 5.0 ? "PASS" : "MISS"});
}

// --- (e) 1,000 event-stream watchers -------------------------------------------------------

// What each descriptor of a process is (/proc/PID/fd: "socket:[N]", a path, ...).
std::map<std::string, std::string> Descriptors(pid_t pid) {
  std::map<std::string, std::string> out;
  std::error_code error;
  for (fs::directory_iterator it("/proc/" + std::to_string(pid) + "/fd", error), end;
       !error && it != end; it.increment(error)) {
    std::error_code unreadable;
    out[it->path().filename()] = fs::read_symlink(it->path(), unreadable).string();
  }
  return out;
}

long OpenDescriptors(pid_t pid) { return static_cast<long>(Descriptors(pid).size()); }

int PortOf(const std::string& url) { return std::atoi(url.substr(url.rfind(':') + 1).c_str()); }

// Whether the `state` events a watcher got hold job `id` going queued, running, succeeded.
bool SawEveryChange(const std::vector<std::string>& states, const std::string& id) {
  const char* expected[] = {"queued", "running", "succeeded"};
  std::size_t next = 0;
  for (const std::string& data : states) {
    const json state = json::parse(data, nullptr, false);
    if (!state.is_object() || state.value("id", "") != id) continue;
    if (next < 3 && state.value("status", "") == expected[next]) ++next;
  }
  return next == 3;
}

void PartE(const Options& options, std::vector<Figure>* figures) {
  const int count = options.quick ? 200 : 1000;
  const int seconds = options.quick ? 10 : 60;
  std::printf(
      "\n(e) %d watchers of GET /v1/events held for %d s while a stiffness-only job is submitted "
      "every second; springtuned --max-connections 1200 --log-level warn\n",
      count, seconds);
  Daemon daemon("e", {"--max-connections", "1200", "--log-level", "warn"}, options.keep);
  const std::string task = Example("table2_sea_j2.json");
  // A warm-up, so that "before" counts what the daemon keeps anyway: its store's read
  // connection per thread (opened at a thread's first read) among them.
  RunBatch(daemon.client(), task, 4);
  if (!daemon.client().List()) throw BenchError("GET /v1/jobs failed");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const long rss_before = daemon.RssKb();
  const auto descriptors_before = Descriptors(daemon.pid());
  const long fds_before = static_cast<long>(descriptors_before.size());
  springtune::bench::SseWatchers watchers(PortOf(daemon.url()), "/v1/events", count);
  const auto connect_deadline = Clock::now() + std::chrono::seconds(30);
  while (watchers.Ready() + watchers.Ended() < count && Clock::now() < connect_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (watchers.Ready() < count) {
    throw BenchError(std::to_string(watchers.Ready()) + " of " + std::to_string(count) +
                     " watchers got their stream (" + std::to_string(watchers.Ended()) +
                     " refused or ended)");
  }
  const long fds_held = OpenDescriptors(daemon.pid());
  std::vector<std::string> ids;
  long rss_peak = daemon.RssKb();
  const auto start = Clock::now();
  for (int s = 0; s < seconds; ++s) {
    ids.push_back(SubmitOrThrow(daemon.client(), task));
    std::this_thread::sleep_until(start + std::chrono::seconds(s + 1));
    rss_peak = std::max(rss_peak, daemon.RssKb());
  }
  WaitFinal(daemon.client(), ids.back());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last events' way out
  int complete = 0;
  std::vector<double> jobs_seen, events_seen;  // per watcher: jobs seen through, state events
  for (int i = 0; i < count; ++i) {
    const std::vector<std::string> states = watchers.States(i);
    int seen = 0;
    for (const std::string& id : ids) seen += SawEveryChange(states, id) ? 1 : 0;
    complete += seen == static_cast<int>(ids.size()) ? 1 : 0;
    jobs_seen.push_back(seen);
    events_seen.push_back(static_cast<double>(states.size()));
  }
  std::printf(
      "per watcher, jobs seen through (min/median/max): %.0f/%.0f/%.0f; state events: "
      "%.0f/%.0f/%.0f (%zu expected)\n",
      Percentile(jobs_seen, 0), Percentile(jobs_seen, 0.5), Percentile(jobs_seen, 1),
      Percentile(events_seen, 0), Percentile(events_seen, 0.5), Percentile(events_seen, 1),
      3 * ids.size());
  const int ended = watchers.Ended();
  watchers.Close();
  long fds_after = -1;
  const auto release_deadline = Clock::now() + std::chrono::seconds(5);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    fds_after = OpenDescriptors(daemon.pid());
  } while (fds_after > fds_before && Clock::now() < release_deadline);
  const long rss_after = daemon.RssKb();
  const double growth = KbToMb(rss_peak - rss_before);
  std::printf(
      "jobs submitted %zu; watchers with every change of every job %d of %d; streams "
      "ended early %d\n",
      ids.size(), complete, count, ended);
  std::printf("VmRSS MB: before %.1f, peak while held %.1f (+%.1f), after close %.1f\n",
              KbToMb(rss_before), KbToMb(rss_peak), growth, KbToMb(rss_after));
  std::printf("descriptors: before %ld, while held %ld, after close %ld\n", fds_before, fds_held,
              fds_after);
  for (const auto& [fd, what] : Descriptors(daemon.pid())) {
    if (descriptors_before.count(fd) == 0)
      std::printf("  new since before: %s -> %s\n", fd.c_str(), what.c_str());
  }
  figures->push_back({'e', "watchers with every change", std::to_string(complete),
                      std::to_string(count), complete == count ? "PASS" : "MISS"});
  figures->push_back({'e', "VmRSS growth MB while held", Format("%.1f", growth), "<= 20",
                      growth <= 20.0 ? "PASS" : "MISS"});
  figures->push_back({'e', "descriptors left after close", std::to_string(fds_after - fds_before),
                      "0", fds_after <= fds_before ? "PASS" : "MISS"});
}

// --- (f) soak: mixed reads and submits -----------------------------------------------------

// A wrk script: GETs of two finished jobs, the list and /healthz in turn, and every 500th
// request of each wrk thread a submit of `task`.
std::string SoakScript(const std::string& a, const std::string& b, const std::string& task) {
  return "local paths = {\"/v1/jobs/" + a + "\", \"/v1/jobs\", \"/healthz\", \"/v1/jobs/" + b +
         "\"}\n"
         "local body = [==[" +
         task +
         "]==]\n"
         "local n = 0\n"
         "request = function()\n"
         "  n = n + 1\n"
         "  if n % 500 == 0 then\n"
         "    return wrk.format(\"POST\", \"/v1/jobs\", {[\"Content-Type\"] = "
         "\"application/json\"}, body)\n"
         "  end\n"
         "  return wrk.format(\"GET\", paths[n % #paths + 1])\n"
         "end\n";
}

void PartF(const Options& options, std::vector<Figure>* figures) {
  RequireWrk();
  const int seconds = options.quick ? 30 : 600;
  const int every = options.quick ? 5 : 30;
  std::printf(
      "\n(f) soak: wrk -t2 -c64 for %d s of GET /v1/jobs/{id} (two finished jobs), GET /v1/jobs, "
      "GET /healthz and, every 500th request, POST /v1/jobs; springtuned default workers, "
      "--log-level warn; VmRSS every %d s\n",
      seconds, every);
  Daemon daemon("f", {"--log-level", "warn"}, options.keep);
  const std::string task = Example("table2_sea_j2.json");
  std::vector<std::string> finished;
  RunBatch(daemon.client(), task, 2, &finished);
  const std::string script_path = MakeTempDir("bench-f-script") + "/soak.lua";
  {
    std::ofstream script(script_path);
    script << SoakScript(finished[0], finished[1], task);
  }
  std::vector<std::pair<int, long>> rss;  // (second, kB)
  WrkRun run;
  std::string failure;
  std::thread load([&] {
    try {
      run = RunWrk(daemon.url(), seconds, "-s " + script_path);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  });
  const auto start = Clock::now();
  for (int s = every; s <= seconds; s += every) {
    std::this_thread::sleep_until(start + std::chrono::seconds(s));
    rss.push_back({s, daemon.RssKb()});
    std::printf("  %4d s  VmRSS %.1f MB\n", s, KbToMb(rss.back().second));
    std::fflush(stdout);
  }
  load.join();
  fs::remove_all(fs::path(script_path).parent_path());
  if (!failure.empty()) throw BenchError(failure);
  PrintWrk("mixed", run);
  // Flat: the mean of the last fifth against the mean of the second fifth (the first is the
  // warm-up: caches and the store's pages filling).
  auto mean_of = [&](std::size_t from, std::size_t to) {
    double sum = 0;
    for (std::size_t i = from; i < to; ++i) sum += static_cast<double>(rss[i].second);
    return sum / static_cast<double>(to - from);
  };
  const std::size_t fifth = std::max<std::size_t>(1, rss.size() / 5);
  const double early = mean_of(fifth, 2 * fifth);
  const double late = mean_of(rss.size() - fifth, rss.size());
  const double drift = 100.0 * (late - early) / early;
  const long errors = run.non_2xx + (run.socket_errors.empty() ? 0 : 1);
  std::printf("requests %ld, not 2xx/3xx %ld, %s; VmRSS %.1f MB early, %.1f MB late: %+.1f %%\n",
              run.requests, run.non_2xx,
              run.socket_errors.empty() ? "no socket errors" : run.socket_errors.c_str(),
              KbToMb(static_cast<long>(early)), KbToMb(static_cast<long>(late)), drift);
  figures->push_back({'f', "soak requests not 2xx/3xx", std::to_string(run.non_2xx), "0",
                      errors == 0 ? "PASS" : "MISS"});
  figures->push_back({'f', "soak VmRSS drift %", Format("%+.1f", drift), "within 5",
                      std::abs(drift) <= 5.0 ? "PASS" : "MISS"});
}

int Usage(const char* why) {
  std::fprintf(stderr,
               "bench_daemon: %s\nusage: bench_daemon [--quick] [--only a,b,c,d,e,f] [--keep]\n",
               why);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--quick") {
      options.quick = true;
    } else if (arg == "--keep") {
      options.keep = true;
    } else if (arg == "--only" && i + 1 < argc) {
      options.parts.clear();
      for (const char c : std::string(argv[++i])) {
        if (c == ',') continue;
        if (c < 'a' || c > 'f') return Usage("--only takes parts a to f, e.g. --only a,c");
        if (options.parts.find(c) == std::string::npos) options.parts += c;
      }
      std::sort(options.parts.begin(), options.parts.end());
      if (options.parts.empty()) return Usage("--only needs at least one part");
    } else {
      return Usage(("unknown argument " + arg).c_str());
    }
  }

  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M", std::localtime(&now));
  std::printf("springtuned end to end (issue 4): %s, %u cores, %s run, parts %s\n", date,
              std::thread::hardware_concurrency(), options.quick ? "quick" : "full",
              options.parts.c_str());
  std::printf("daemon %s\n", SPRINGTUNED);

  std::vector<Figure> figures;
  std::vector<std::string> errors;
  std::string loads;  // the 1-minute load average as each part started
  for (const char part : options.parts) {
    loads += std::string(loads.empty() ? "" : ", ") + part + " " + LoadAverage();
    try {
      switch (part) {
        case 'a':
          PartA(options, &figures);
          break;
        case 'b':
          PartB(options, &figures);
          break;
        case 'c':
          PartC(options, &figures);
          break;
        case 'd':
          PartD(options, &figures);
          break;
        case 'e':
          PartE(options, &figures);
          break;
        default:
          PartF(options, &figures);
          break;
      }
    } catch (const std::exception& e) {
      std::printf("(%c) could not run: %s\n", part, e.what());
      errors.push_back(std::string(1, part) + ": " + e.what());
      figures.push_back({part, "could not run", "-", "-", "ERROR"});
    }
    std::fflush(stdout);
  }

  std::printf("\nsummary\n%-4s %-34s %12s %12s  %s\n", "part", "figure", "measured", "target",
              "verdict");
  for (const Figure& f : figures) {
    std::printf("%-4c %-34s %12s %12s  %s\n", f.part, f.what.c_str(), f.value.c_str(),
                f.target.c_str(), f.verdict.c_str());
  }
  std::printf("load average (1 min) as each part started: %s; at the end: %s\n", loads.c_str(),
              LoadAverage().c_str());
  for (const std::string& e : errors) std::printf("could not run (%s)\n", e.c_str());
  return errors.empty() ? 0 : 1;
}
