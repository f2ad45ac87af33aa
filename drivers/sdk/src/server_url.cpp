// The daemon's URL for the SDK (server_url.hpp): proto's parser of the daemon's address
// (proto/server_url.hpp, shared with the CLI), plus the one mistake peculiar to a WebSocket
// client, a ws:// address.
#include "server_url.hpp"

#include <cctype>
#include <string>

#include "springtune/proto/server_url.hpp"

namespace springtune::drivers::detail {
namespace {

ParsedServerUrl Bad(std::string_view text, const std::string& what) {
  return {std::nullopt, "\"" + std::string(text) + "\": " + what +
                            " (expected http://HOST:PORT, e.g. http://127.0.0.1:8080)"};
}

bool StartsWithNoCase(std::string_view text, std::string_view prefix) {
  if (text.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(text[i])) != prefix[i]) return false;
  }
  return true;
}

}  // namespace

std::string ServerUrl::Authority() const { return proto::ServerUrl{host, port}.Authority(); }

std::string ServerUrl::WebSocketUrl() const { return "ws://" + Authority() + kConnectPath; }

ParsedServerUrl ParseServerUrl(std::string_view text) {
  if (StartsWithNoCase(text, "ws://") || StartsWithNoCase(text, "wss://")) {
    return Bad(text, "give the daemon's http:// address, the SDK adds the WebSocket path");
  }
  const proto::ParsedServerUrl parsed = proto::ParseServerUrl(text);
  if (!parsed.url) return Bad(text, parsed.error);
  return {ServerUrl{parsed.url->host, parsed.url->port}, ""};
}

}  // namespace springtune::drivers::detail
