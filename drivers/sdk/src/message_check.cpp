// Checking outgoing messages (message_check.hpp).
#include "message_check.hpp"

#include <cstddef>
#include <exception>
#include <utility>

namespace springtune::drivers::detail {

CheckedText SerializeChecked(const proto::driver::DriverMessage& message) {
  try {
    std::string text = proto::driver::Serialize(message);
    const proto::driver::Parsed<proto::driver::DriverMessage> back =
        proto::driver::ParseDriverMessage(text);
    if (back.ok()) return {std::move(text), ""};
    if (!back.error) return {std::nullopt, "the message does not parse back"};
    return {std::nullopt, back.error->message};
  } catch (const std::exception& e) {
    return {std::nullopt, std::string("the message cannot be serialised: ") + e.what()};
  }
}

std::string ClipReason(std::string reason) {
  const auto limit = static_cast<std::size_t>(proto::driver::kMaxTextLength) - 3;
  std::size_t points = 0;
  for (std::size_t i = 0; i < reason.size(); ++i) {
    // A code point starts at every byte that is not a UTF-8 continuation byte (10xxxxxx).
    if ((static_cast<unsigned char>(reason[i]) & 0xC0U) != 0x80U && points++ == limit) {
      reason.resize(i);
      reason += "...";
      break;
    }
  }
  return reason;
}

}  // namespace springtune::drivers::detail
