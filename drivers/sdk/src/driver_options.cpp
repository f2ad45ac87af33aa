// Checking a driver's options (driver_options.hpp).
#include "springtune/drivers/driver_options.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <utility>

#include "server_url.hpp"

namespace springtune::drivers {
namespace {

bool IsNameChar(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-';
}

std::string CheckSeconds(const char* field, double value) {
  if (std::isfinite(value) && value > 0.0) return "";
  std::ostringstream out;
  out << field << ": expected a duration > 0 s, got " << value;
  return out.str();
}

}  // namespace

std::string TokenFromEnvironment() {
  const char* token = std::getenv("SPRINGTUNE_TOKEN");
  return token == nullptr ? std::string() : std::string(token);
}

std::string DriverOptions::Validate() const {
  if (const auto url = detail::ParseServerUrl(server); !url.url) return "server: " + url.error;

  // Empty is allowed: a daemon without a token file (loopback only) takes drivers without one.
  for (const char c : token) {
    // Printable ASCII without spaces: anything else would break (or inject into) the header.
    if (c <= ' ' || c > '~') {
      return "token: has a character that cannot go in an Authorization header (control, space "
             "or non-ASCII)";
    }
  }

  if (name.empty()) return "name: empty (the name the arm registers under, [A-Za-z0-9_.-]{1,64})";
  if (name.size() > 64) {
    return "name: " + std::to_string(name.size()) + " characters, at most 64 are allowed";
  }
  for (const char c : name) {
    if (!IsNameChar(c)) {
      return "name: \"" + name + "\" has a '" + std::string(1, c) +
             "' (allowed: letters, digits, '_', '.', '-')";
    }
  }

  if (std::string error = backoff.Validate(); !error.empty()) return error;
  for (const auto& [field, value] :
       {std::pair<const char*, double>{"connect_timeout_s", connect_timeout_s},
        {"welcome_timeout_s", welcome_timeout_s},
        {"silence_timeout_s", silence_timeout_s}}) {
    if (std::string error = CheckSeconds(field, value); !error.empty()) return error;
  }
  if (max_message_bytes < 1024) {
    return "max_message_bytes: expected at least 1024, got " + std::to_string(max_message_bytes);
  }
  return "";
}

}  // namespace springtune::drivers
