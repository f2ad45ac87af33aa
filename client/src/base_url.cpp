// The base URL (base_url.hpp): proto's parser of the daemon's address (proto/server_url.hpp,
// shared with the driver SDK), its errors as the client's kBadUrl.
#include "springtune/client/base_url.hpp"

#include <string>

#include "springtune/proto/server_url.hpp"

namespace springtune::client {

std::string BaseUrl::Authority() const { return proto::ServerUrl{host, port}.Authority(); }

std::string BaseUrl::ToString() const { return proto::ServerUrl{host, port}.HttpUrl(); }

Outcome<BaseUrl> ParseBaseUrl(std::string_view text) {
  const proto::ParsedServerUrl parsed = proto::ParseServerUrl(text);
  if (!parsed.url) {
    return ClientError{0, kBadUrl,
                       "bad server URL \"" + std::string(text) + "\": " + parsed.error +
                           " (expected http://HOST:PORT, e.g. http://127.0.0.1:8080)",
                       ""};
  }
  return BaseUrl{parsed.url->host, parsed.url->port};
}

}  // namespace springtune::client
