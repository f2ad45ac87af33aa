// Decoding a server's 4xx/5xx answer into a ClientError (outcome.hpp).
#include <nlohmann/json.hpp>
#include <string>

#include "springtune/client/outcome.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;

// The start of a body for a message: enough to recognise a proxy's page, never a whole page,
// and only printable ASCII so that a message stays one line.
std::string Excerpt(std::string_view body) {
  constexpr std::size_t kMax = 200;
  std::string out;
  for (const char c : body.substr(0, kMax)) {
    const auto u = static_cast<unsigned char>(c);
    out += (u >= 0x20 && u < 0x7f) ? c : ' ';
  }
  if (body.size() > kMax) out += "...";
  return out;
}

std::string StringMember(const json& object, const char* name) {
  const auto it = object.find(name);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

}  // namespace

ClientError ErrorFromResponse(int http_status, std::string_view reason, std::string_view body,
                              std::string_view server, std::string_view what) {
  ClientError error;
  error.http_status = http_status;
  const std::string status_text =
      std::to_string(http_status) + (reason.empty() ? "" : " " + std::string(reason));

  const json doc = json::parse(body.begin(), body.end(), nullptr, false);
  if (doc.is_object()) {
    const auto inner = doc.find("error");
    if (inner != doc.end() && inner->is_object()) {
      error.code = StringMember(*inner, "code");
      error.message = StringMember(*inner, "message");
      error.path = StringMember(*inner, "path");
      // A document without a code is still the server's word; keep what it said, but give
      // scripts a code to branch on.
      if (error.code.empty()) error.code = kHttpError;
      if (error.message.empty()) {
        error.message = std::string(server) + " answered " + status_text + " to " +
                        std::string(what) + " (" + error.code + ")";
      }
      return error;
    }
  }
  error.code = kHttpError;
  error.message = std::string(server) + " answered " + status_text + " to " + std::string(what) +
                  " without an error document";
  if (!body.empty()) error.message += ": " + Excerpt(body);
  return error;
}

}  // namespace springtune::client
