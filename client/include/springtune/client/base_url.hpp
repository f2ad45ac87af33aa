// The daemon's address as the client is given it: `http://HOST:PORT` (contract.md `--server
// URL`). Plain http:// only: this client speaks HTTP/1.1 over TCP without TLS, so a remote
// daemon is reached over a TLS-terminating proxy or an SSH tunnel, never silently in clear
// text by a user who typed https://. HOST is a name, an IPv4 address or an IPv6 address in
// brackets; PORT defaults to 80; a trailing "/" is allowed, any other path, query, fragment
// or user info is refused (the API's paths are fixed, and a credential in a URL ends up in
// shell histories: the token goes in --token). An error names the part that is wrong.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "springtune/client/outcome.hpp"

namespace springtune::client {

struct BaseUrl {
  std::string host;  // without the brackets of an IPv6 address
  std::uint16_t port = 80;

  // "HOST:PORT" for the Host header, an IPv6 address in brackets.
  std::string Authority() const;
  // "http://HOST:PORT", the form every message names the server by.
  std::string ToString() const;
};

// kBadUrl errors, with http_status 0.
Outcome<BaseUrl> ParseBaseUrl(std::string_view text);

}  // namespace springtune::client
