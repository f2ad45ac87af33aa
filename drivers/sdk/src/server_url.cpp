// Parsing the daemon's URL (server_url.hpp).
#include "server_url.hpp"

#include <cctype>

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

// '_' because container names (compose services) may carry one.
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

std::string ServerUrl::WebSocketUrl() const { return "ws://" + Authority() + kConnectPath; }

ParsedServerUrl ParseServerUrl(std::string_view text) {
  if (text.empty()) return Bad(text, "it is empty");
  if (StartsWithNoCase(text, "https://")) {
    return Bad(text, "https is not supported, the SDK speaks plain http:// (ws://) only");
  }
  if (StartsWithNoCase(text, "ws://") || StartsWithNoCase(text, "wss://")) {
    return Bad(text, "give the daemon's http:// address, the SDK adds the WebSocket path");
  }
  if (!StartsWithNoCase(text, "http://")) return Bad(text, "the scheme http:// is missing");

  const std::string_view rest = text.substr(7);
  const std::size_t authority_end = rest.find_first_of("/?#");
  const std::string_view authority = rest.substr(0, authority_end);
  if (authority_end != std::string_view::npos && rest.substr(authority_end) != "/") {
    return Bad(text, "unexpected \"" + std::string(rest.substr(authority_end)) +
                         "\" after the port (no path, query or fragment)");
  }
  if (authority.find('@') != std::string_view::npos) {
    return Bad(text, "user info before the host is not supported (the token goes in `token`)");
  }

  ServerUrl url;
  std::string_view port_text;
  bool has_port = false;
  if (!authority.empty() && authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return Bad(text, "the IPv6 address lacks its ']'");
    const std::string_view address = authority.substr(1, close - 1);
    if (address.empty()) return Bad(text, "the IPv6 address in [] is empty");
    for (const char c : address) {
      if (!IsIpv6Char(c)) return Bad(text, "the IPv6 address has a '" + std::string(1, c) + "'");
    }
    url.host = std::string(address);
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') {
        return Bad(text, "unexpected \"" + std::string(after) + "\" after the IPv6 address");
      }
      has_port = true;
      port_text = after.substr(1);
    }
  } else {
    const std::size_t colon = authority.rfind(':');
    const std::string_view host = authority.substr(0, colon);
    if (host.empty()) return Bad(text, "the host is missing");
    for (const char c : host) {
      if (!IsHostNameChar(c)) {
        return Bad(text, "the host has a '" + std::string(1, c) + "' (an IPv6 address goes in [])");
      }
    }
    url.host = std::string(host);
    if (colon != std::string_view::npos) {
      has_port = true;
      port_text = authority.substr(colon + 1);
    }
  }

  if (has_port) {
    if (port_text.empty()) return Bad(text, "the port after ':' is missing");
    unsigned long port = 0;
    for (const char c : port_text) {
      if (!std::isdigit(static_cast<unsigned char>(c))) {
        return Bad(text, "the port \"" + std::string(port_text) + "\" is not a number");
      }
      if (port <= 65535) port = port * 10 + static_cast<unsigned long>(c - '0');
    }
    if (port < 1 || port > 65535) {
      return Bad(text, "the port " + std::string(port_text) + " is outside 1..65535");
    }
    url.port = static_cast<std::uint16_t>(port);
  }
  return {url, ""};
}

}  // namespace springtune::drivers::detail
