// Private to the server: what the HTTP session reads off a request Beast parsed, apart from the
// socket, so that the fuzz target of the request path (tests/fuzz/http_request_fuzzer.cpp) runs
// exactly what the session runs: the router's HttpRequest (header names lower-cased) and the
// reason a driver's WebSocket upgrade cannot be accepted.
#pragma once

#include <algorithm>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cctype>
#include <string>

#include "springtune/server/router.hpp"

namespace springtune::server {

// The router's view of `req`; its body is moved out when `with_body` (else left for later).
inline HttpRequest RequestOf(boost::beast::http::request<boost::beast::http::string_body>& req,
                             bool with_body) {
  HttpRequest request;
  request.method = std::string(req.method_string());
  request.target = std::string(req.target());
  for (const auto& field : req) {
    std::string name(field.name_string());
    std::transform(name.begin(), name.end(), name.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    request.headers[name] = std::string(field.value());
  }
  if (with_body) request.body = std::move(req.body());
  return request;
}

// What keeps Beast's websocket accept from taking the upgrade (RFC 6455 §4.2.1); empty when
// nothing does. Checked first so that the answer is this daemon's JSON 426, not Beast's own
// plain-text 400 or an empty 200.
inline std::string HandshakeProblem(
    const boost::beast::http::request<boost::beast::http::string_body>& req) {
  namespace http = boost::beast::http;
  if (req.version() != 11) return "a WebSocket upgrade needs HTTP/1.1";
  if (!boost::beast::websocket::is_upgrade(req)) {
    return "a WebSocket upgrade needs `Connection: Upgrade` and `Upgrade: websocket`";
  }
  const auto key = req[http::field::sec_websocket_key];
  if (key.empty() || key.size() > 24) return "Sec-WebSocket-Key is missing or malformed";
  if (req[http::field::sec_websocket_version] != "13") return "Sec-WebSocket-Version must be 13";
  return "";
}

}  // namespace springtune::server
