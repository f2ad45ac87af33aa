// A lab's own C++ client built against the installed springtune::client: the daemon's URL
// parsed and a Client created for it (no connection is opened before the first call), and an
// event stream as GET /v1/jobs/{id}/events sends it parsed into its `state` event. Nothing here
// needs a daemon; the install test checks the line it prints.
#include <cstdio>
#include <string>

#include "springtune/client/client.hpp"
#include "springtune/client/sse.hpp"

namespace client = springtune::client;

int main() {
  client::ClientOptions options;
  options.server = "http://[::1]:8081/";
  auto created = client::Client::Create(options);
  if (!created) {
    std::fprintf(stderr, "Client::Create: %s\n", created.error().message.c_str());
    return 1;
  }
  const auto refused = client::ParseBaseUrl("https://127.0.0.1:8080");

  std::string state;
  client::SseParser parser;
  const client::SseParser::Handler on_event = [&](const client::SseEvent& event) {
    state = event.type + " " + nlohmann::json::parse(event.data).at("status").get<std::string>();
    return true;
  };
  // Split mid-document, as bytes come off a socket.
  parser.Feed(": keep-alive\r\nevent: state\r\ndata: {\"status\":", on_event);
  parser.Feed("\"queued\"}\r\n\r\n", on_event);
  std::printf("client for %s; https refused: %s; event %s\n", created->server().ToString().c_str(),
              refused ? "no" : refused.error().code.c_str(), state.c_str());
  return 0;
}
