// libFuzzer target: the task parser (proto::ParseTask) on arbitrary bytes. It must never crash,
// hang or leak, and must answer every input with a task or an error document that names a code
// (ASan and UBSan watch the first; libFuzzer's -timeout the second). Seeded from examples/.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "springtune/proto/task.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const springtune::proto::ParsedTask parsed = springtune::proto::ParseTask(text);
  if (!parsed.ok() && (!parsed.error || parsed.error->code.empty())) std::abort();
  return 0;
}
