// A driver message serialised and read back with the protocol's own parser before it is sent
// (issue 5: messages "validated on both sides"). The daemon parses with the same
// ParseDriverMessage, so a message that fails here would be refused there: a bug of the arm
// (a NaN in a report, telemetry arrays of different lengths) is reported at the arm, naming the
// field, instead of as a dropped message at the daemon. Private to the SDK.
#pragma once

#include <optional>
#include <string>

#include "springtune/proto/driver_protocol.hpp"

namespace springtune::drivers::detail {

struct CheckedText {
  std::optional<std::string> text;  // the frame to send
  std::string error;                // why not: the parser's message (and path)
};

// Never throws (a serialiser's exception, e.g. on text that is not UTF-8, becomes the error).
CheckedText SerializeChecked(const proto::driver::DriverMessage& message);

// A reason cut to what the protocol takes (kMaxTextLength code points, with room for "..."),
// at a character boundary: a long exception text must not turn a refusal into no message.
std::string ClipReason(std::string reason);

}  // namespace springtune::drivers::detail
