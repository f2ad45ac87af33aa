// libFuzzer target: the arm-driver protocol reader (proto::driver::ParseDriverMessage) on
// arbitrary bytes. Besides never crashing, a message it accepts must serialise to text that it
// accepts again (what the daemon relays, the SDK reads). Seeded from tests/fuzz/corpus/driver.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "springtune/proto/driver_protocol.hpp"

namespace driver = springtune::proto::driver;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto parsed = driver::ParseDriverMessage(text);
  if (!parsed.ok()) {
    if (!parsed.error || parsed.error->code.empty()) std::abort();
    return 0;
  }
  const auto again = driver::ParseDriverMessage(driver::Serialize(*parsed.message));
  if (!again.ok()) std::abort();
  return 0;
}
