// Test helpers shared by the tests that drive a real springtuned through the client library
// (daemon_test.cpp, postgres_daemon_test.cpp): the examples, a solve that surely runs for a
// while, a client, and waiting for a job to finish or to report an iteration, or for /healthz.
#pragma once

#include <chrono>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include "springtune/client/client.hpp"

namespace springtune::testing {

inline std::string Example(const std::string& name) {
  std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/" + name);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A three-link J1 optimisation with 12 harmonics: about 13 iterations a second for its whole
// `time_limit`, so it is surely running when a test acts on it.
inline std::string SlowTask(double time_limit_s) {
  nlohmann::json task = nlohmann::json::parse(Example("three_link_optimize.json"));
  nlohmann::json& optimize = task["trajectory"]["optimize"];
  optimize.erase("max_harmonics");
  optimize["harmonics"] = 12;
  optimize["solver"] = {
      {"tolerance", 1e-12}, {"max_iterations", 100000}, {"time_limit", time_limit_s}};
  task["index"] = "J1";
  return task.dump();
}

inline client::Client Connect(const std::string& url, const std::string& token = "") {
  client::ClientOptions options;
  options.server = url;
  options.token = token;
  auto made = client::Client::Create(options);
  if (!made) throw std::runtime_error("client: " + made.error().message);
  return std::move(made.value());
}

inline client::JobResult WaitFinished(client::Client& c, const std::string& id,
                                      std::chrono::seconds timeout = std::chrono::seconds(120)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    auto r = c.Result(id);
    if (!r) throw std::runtime_error("result: " + r.error().message);
    if (r->finished() || std::chrono::steady_clock::now() > deadline) return std::move(r.value());
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

// Polls /healthz (up to `timeout`) until its status is `status` ("ok", "store_failing"); returns
// the last report (none if the daemon never answered one).
inline std::optional<client::HealthReport> WaitForHealth(
    client::Client& c, const std::string& status,
    std::chrono::seconds timeout = std::chrono::seconds(15)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::optional<client::HealthReport> health;
  while (true) {
    if (auto h = c.Health(); h) health = std::move(h.value());
    if ((health && health->status == status) || std::chrono::steady_clock::now() > deadline) {
      return health;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// Waits until the job reports a solver iteration (it is running in a worker).
inline bool WaitForProgress(client::Client& c, const std::string& id) {
  bool seen = false;
  const auto w = c.Watch(id, [&](const std::string& event, const nlohmann::json&) {
    seen = event == "progress";
    return !seen;
  });
  return w.ok() && seen;
}

}  // namespace springtune::testing
