// The daemon's address as its clients are given it: `http://HOST[:PORT][/]` (contract.md
// `--server URL`), parsed once here for the CLI and client library (client/base_url.hpp) and for
// the driver SDK (drivers/sdk), which used to carry a copy each. Plain http:// only: springtune's
// clients speak HTTP/1.1 (and WebSocket) over TCP without TLS, so a remote daemon is reached
// through a TLS-terminating proxy or an SSH tunnel, never silently in clear text by a user who
// typed https://. HOST is a name, an IPv4 address or an IPv6 address in brackets; PORT defaults
// to 80; a trailing "/" is allowed, any other path, query, fragment or user info is refused
// (the API's paths are fixed, and a credential in a URL ends up in shell histories and logs:
// the token goes in a header). Its own small library (springtune::server_url), free of the
// rest of proto, so that the client library stays light.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace springtune::proto {

struct ServerUrl {
  std::string host;  // without the brackets of an IPv6 address
  std::uint16_t port = 80;

  std::string Authority() const;  // "HOST:PORT", an IPv6 address in brackets: the Host header
  std::string HttpUrl() const;    // "http://HOST:PORT", the form messages name the server by
};

struct ParsedServerUrl {
  std::optional<ServerUrl> url;
  // When url is empty: what is wrong, naming the part ("the port \"x\" is not a number"),
  // without the text itself (the caller says which option held it).
  std::string error;
};

ParsedServerUrl ParseServerUrl(std::string_view text);

}  // namespace springtune::proto
