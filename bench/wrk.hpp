// wrk (Debian package `wrk`) run from a benchmark and its output read: the load generator of
// bench_daemon and bench_reads. -t2 -c64, as in the issues' figures.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>

#ifndef SPRINGTUNE_WRK
#define SPRINGTUNE_WRK "/usr/bin/wrk"
#endif

namespace springtune::bench {

// "14.74ms" -> 14.74; us, ms, s and m as wrk prints them.
inline double WrkDurationMs(const std::string& text) {
  std::size_t used = 0;
  const double v = std::stod(text, &used);
  const std::string unit = text.substr(used);
  if (unit == "us") return v / 1000.0;
  if (unit == "ms") return v;
  if (unit == "s") return v * 1000.0;
  if (unit == "m") return v * 60000.0;
  throw std::runtime_error("wrk printed a duration in \"" + unit + "\"");
}

struct WrkRun {
  double requests_per_s = 0.0;
  double latency_avg_ms = 0.0, latency_stdev_ms = 0.0, latency_max_ms = 0.0;
  double p50_ms = 0.0, p75_ms = 0.0, p90_ms = 0.0, p99_ms = 0.0;
  long requests = 0;
  long non_2xx = 0;
  std::string socket_errors;  // wrk's line, empty when none
  std::string output;
};

inline WrkRun RunWrk(const std::string& url, int seconds, const std::string& options = "") {
  const std::string command = std::string(SPRINGTUNE_WRK) + " -t2 -c64 -d" +
                              std::to_string(seconds) + "s --latency " + options +
                              (options.empty() ? "" : " ") + url + " 2>&1";
  std::fflush(stdout);
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) throw std::runtime_error("cannot run " + command);
  WrkRun run;
  char chunk[4096];
  std::size_t n = 0;
  while ((n = std::fread(chunk, 1, sizeof chunk, pipe)) > 0) run.output.append(chunk, n);
  const int status = pclose(pipe);
  if (status != 0) throw std::runtime_error(command + " failed:\n" + run.output);
  std::istringstream lines(run.output);
  std::string line;
  bool have_rate = false;
  while (std::getline(lines, line)) {
    std::istringstream words(line);
    std::string first;
    words >> first;
    std::string a, b, c;
    if (first == "Latency" && words >> a >> b >> c) {
      run.latency_avg_ms = WrkDurationMs(a);
      run.latency_stdev_ms = WrkDurationMs(b);
      run.latency_max_ms = WrkDurationMs(c);
    } else if (first == "50%" && words >> a) {
      run.p50_ms = WrkDurationMs(a);
    } else if (first == "75%" && words >> a) {
      run.p75_ms = WrkDurationMs(a);
    } else if (first == "90%" && words >> a) {
      run.p90_ms = WrkDurationMs(a);
    } else if (first == "99%" && words >> a) {
      run.p99_ms = WrkDurationMs(a);
    } else if (first == "Requests/sec:" && words >> a) {
      run.requests_per_s = std::stod(a);
      have_rate = true;
    } else if (first == "Non-2xx") {
      run.non_2xx = std::atol(line.substr(line.find(':') + 1).c_str());
    } else if (first == "Socket") {
      run.socket_errors = line.substr(line.find_first_not_of(' '));
    } else if (line.find(" requests in ") != std::string::npos) {
      run.requests = std::atol(first.c_str());
    }
  }
  if (!have_rate)
    throw std::runtime_error("no Requests/sec in the output of " + command + ":\n" + run.output);
  return run;
}

inline void PrintWrk(const char* label, const WrkRun& w) {
  std::printf("%-22s %10.0f %8.2f %8.2f %8.2f %8.2f %8.2f %9.2f %10ld\n", label, w.requests_per_s,
              w.latency_avg_ms, w.p50_ms, w.p75_ms, w.p90_ms, w.p99_ms, w.latency_max_ms,
              w.requests);
  if (w.non_2xx != 0) std::printf("  %ld answers were not 2xx/3xx\n", w.non_2xx);
  if (!w.socket_errors.empty()) std::printf("  %s\n", w.socket_errors.c_str());
}

}  // namespace springtune::bench
