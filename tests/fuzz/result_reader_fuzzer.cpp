// libFuzzer target: the reader of result documents (proto::driver::DispatchFromJob, what turns
// a stored job's task and result into a dispatch, and ReadSpringChoice, the body's "springs").
// An input is {"task": T, "result": R, "cycles": N, "springs": S}; only a task the task parser
// accepts goes on (the store holds no other), while the result, the cycles and the springs may
// be anything. The reader must never crash, answer every input with a dispatch or an error
// naming a code, and a dispatch it builds must pass the daemon-message parser the driver runs
// (its own promise, driver_protocol.hpp). Seeded from tests/fuzz/corpus/result.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/task.hpp"

namespace driver = springtune::proto::driver;
using nlohmann::json;

namespace {

template <typename T>
void CheckBuilt(const driver::Parsed<T>& built) {
  if (!built.ok()) {
    if (!built.error || built.error->code.empty()) std::abort();
    return;
  }
  const auto again =
      driver::ParseDaemonMessage(driver::Serialize(driver::DaemonMessage(*built.message)));
  if (!again.ok()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const json input = json::parse(data, data + size, nullptr, false);
  if (!input.is_object() || !input.contains("task") || !input.contains("result")) return 0;
  if (!springtune::proto::ParseTaskJson(input["task"]).ok()) return 0;
  int cycles = 1;
  if (input.contains("cycles") && input["cycles"].is_number_integer()) {
    cycles = static_cast<int>(input["cycles"].get<std::int64_t>() % 1000);
  }
  const json& task = input["task"];
  const json& result = input["result"];
  CheckBuilt(driver::DispatchFromJob(task, result, "e-1", "j-1", cycles));
  if (input.contains("springs")) {
    const auto choice = driver::ReadSpringChoice(input["springs"]);
    if (!choice.ok()) {
      if (!choice.error || choice.error->code.empty()) std::abort();
      return 0;
    }
    CheckBuilt(driver::DispatchFromJob(task, result, "e-1", "j-1", cycles, *choice.message));
  }
  return 0;
}
