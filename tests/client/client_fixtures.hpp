// What the client library's loopback tests share: a Client for a TestServer, and a job
// document as API.md describes it.
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <utility>

#include "springtune/client/client.hpp"
#include "test_server.hpp"

namespace springtune::client::testing {

inline Client MakeClient(const TestServer& server, ClientOptions options = {}) {
  options.server = server.url();
  Outcome<Client> client = Client::Create(std::move(options));
  EXPECT_TRUE(client.ok()) << client.error().message;
  return std::move(client).value();
}

inline const nlohmann::json kJob = {{"id", "j1"},
                                    {"status", "succeeded"},
                                    {"created_ms", 1},
                                    {"attempts", 1},
                                    {"progress", nlohmann::json::object()},
                                    {"result", {{"stiffness", {0.21, 0.09}}}}};

}  // namespace springtune::client::testing
