// Parsing the daemon's URL (server_url.hpp).
#include "springtune/proto/server_url.hpp"

#include <cctype>
#include <string>

namespace springtune::proto {
namespace {

ParsedServerUrl Bad(const std::string& what) { return {std::nullopt, what}; }

bool StartsWithNoCase(std::string_view text, std::string_view prefix) {
  if (text.size() < prefix.size()) return false;
  for (std::size_t i = 0; i < prefix.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(text[i])) != prefix[i]) return false;
  }
  return true;
}

// RFC 3986 reg-name, restricted to what resolvers accept; '_' because container names
// (compose services) may carry one.
bool IsHostNameChar(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.' || c == '_';
}

bool IsIpv6Char(char c) {
  return std::isxdigit(static_cast<unsigned char>(c)) || c == ':' || c == '.';
}

}  // namespace

std::string ServerUrl::Authority() const {
  const bool ipv6 = host.find(':') != std::string::npos;
  return (ipv6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

std::string ServerUrl::HttpUrl() const { return "http://" + Authority(); }

ParsedServerUrl ParseServerUrl(std::string_view text) {
  if (text.empty()) return Bad("it is empty");
  const std::size_t scheme_end = text.find("://");
  if (scheme_end == std::string_view::npos) return Bad("the scheme http:// is missing");
  if (StartsWithNoCase(text, "https://")) {
    return Bad(
        "https is not supported: springtune speaks plain http:// only (reach a remote daemon "
        "through a TLS-terminating proxy or an SSH tunnel)");
  }
  if (!StartsWithNoCase(text, "http://")) {
    return Bad("unsupported scheme \"" + std::string(text.substr(0, scheme_end)) + "\"");
  }

  const std::string_view rest = text.substr(7);
  const std::size_t authority_end = rest.find_first_of("/?#");
  const std::string_view authority = rest.substr(0, authority_end);
  if (authority_end != std::string_view::npos) {
    const std::string_view tail = rest.substr(authority_end);
    if (tail != "/") {
      return Bad("unexpected \"" + std::string(tail) +
                 "\" after the port (no path, query or fragment)");
    }
  }
  if (authority.find('@') != std::string_view::npos) {
    return Bad(
        "user info before the host is not supported (a token goes in its own option, not "
        "the URL)");
  }

  ServerUrl url;
  std::string_view port_text;
  bool has_port = false;
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return Bad("the IPv6 address lacks its ']'");
    const std::string_view address = authority.substr(1, close - 1);
    if (address.empty()) return Bad("the IPv6 address in [] is empty");
    for (const char c : address) {
      if (!IsIpv6Char(c)) {
        return Bad("the IPv6 address \"" + std::string(address) + "\" has a '" + std::string(1, c) +
                   "'");
      }
    }
    url.host = std::string(address);
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') {
        return Bad("unexpected \"" + std::string(after) + "\" after the IPv6 address");
      }
      has_port = true;
      port_text = after.substr(1);
    }
  } else {
    const std::size_t colon = authority.rfind(':');
    const std::string_view host = authority.substr(0, colon);
    if (host.empty()) return Bad("the host is missing");
    for (const char c : host) {
      if (!IsHostNameChar(c)) {
        return Bad("the host \"" + std::string(host) + "\" has a '" + std::string(1, c) +
                   "' (an IPv6 address goes in [])");
      }
    }
    url.host = std::string(host);
    if (colon != std::string_view::npos) {
      has_port = true;
      port_text = authority.substr(colon + 1);
    }
  }

  if (has_port) {
    if (port_text.empty()) return Bad("the port after ':' is missing");
    unsigned long port = 0;
    for (const char c : port_text) {
      if (!std::isdigit(static_cast<unsigned char>(c))) {
        return Bad("the port \"" + std::string(port_text) + "\" is not a number");
      }
      if (port <= 65535) port = port * 10 + static_cast<unsigned long>(c - '0');
    }
    if (port < 1 || port > 65535) {
      return Bad("the port " + std::string(port_text) + " is outside 1..65535");
    }
    url.port = static_cast<std::uint16_t>(port);
  }
  return {url, ""};
}

}  // namespace springtune::proto
