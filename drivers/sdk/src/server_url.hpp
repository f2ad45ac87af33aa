// The daemon's address as a driver is given it, `http://HOST[:PORT][/]`, turned into what the
// WebSocket upgrade needs: the host to resolve, the port, the Host header and the fixed path
// /v1/drivers/connect. Private to the SDK; DriverOptions::Validate() reports its errors. The
// parser and its rules are the springtune CLI's, shared in proto/server_url.hpp: plain http
// only, no path or user info (the API's paths are fixed; a token in a URL ends up in logs, it
// goes in the header).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace springtune::drivers::detail {

inline constexpr const char* kConnectPath = "/v1/drivers/connect";

struct ServerUrl {
  std::string host;  // without the brackets of an IPv6 address
  std::uint16_t port = 80;

  std::string Authority() const;     // "HOST:PORT", IPv6 in brackets: the Host header
  std::string WebSocketUrl() const;  // "ws://HOST:PORT/v1/drivers/connect", for messages
};

struct ParsedServerUrl {
  std::optional<ServerUrl> url;
  std::string error;  // what is wrong, when url is empty
};

ParsedServerUrl ParseServerUrl(std::string_view text);

}  // namespace springtune::drivers::detail
