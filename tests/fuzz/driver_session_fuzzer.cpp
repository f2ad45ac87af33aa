// libFuzzer target: what the daemon does with the text messages of an arm driver's WebSocket
// session. DriverSession::OnFrame is a member of the socket's session (it sends and closes on
// the stream), so this target runs the same steps on the parts below it, which hold no socket:
// every frame through proto's driver parser, the first one as the hello the hub registers, a
// dispatch of a stored succeeded job to the registered driver (the result of
// examples/table2_sea_j1.json, solved once), then every later frame into DriverHub::OnMessage,
// which writes the execution, its telemetry and its report to a real SQLite store; a frame that
// does not parse ends the session, as OnFrame unregisters the driver and closes. The input is
// one frame a line; EXEC in a frame stands for the dispatched execution's id (random, so the
// fuzzer could not guess it). Seeded from tests/fuzz/corpus/session.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "springtune/proto/driver_protocol.hpp"
#include "springtune/proto/solve.hpp"
#include "springtune/proto/task.hpp"
#include "springtune/server/driver_hub.hpp"
#include "springtune/server/job_store.hpp"

namespace driver = springtune::proto::driver;
namespace server = springtune::server;

namespace {

// The session's side of the hub: what the hub sends (a dispatch) is kept, so that the
// execution's id can stand for EXEC.
class RecordingLink : public server::DriverLink {
 public:
  void Send(std::string text) override { sent.push_back(std::move(text)); }
  void Close(const std::string& reason) override { closed = reason; }
  std::vector<std::string> sent;
  std::string closed;
};

struct World {
  std::unique_ptr<server::JobStore> store;
  std::string job;
  std::string dir;  // removed at exit
};

World& TheWorld() {
  static World* world = [] {
    spdlog::set_level(spdlog::level::off);
    auto* w = new World;
    char tmpl[] = "/tmp/springtune-fuzz-session-XXXXXX";
    if (mkdtemp(tmpl) == nullptr) std::abort();
    w->dir = tmpl;
    std::atexit([] { std::filesystem::remove_all(TheWorld().dir); });
    w->store = server::OpenSqliteJobStore(w->dir + "/jobs.db");
    std::ifstream in(std::string(SPRINGTUNE_SOURCE_DIR) + "/examples/table2_sea_j1.json");
    std::stringstream task;
    task << in.rdbuf();
    const auto parsed = springtune::proto::ParseTask(task.str());
    if (!parsed.ok()) std::abort();
    const auto solved = springtune::proto::SolveTask(*parsed.task);
    if (!solved.result) std::abort();
    w->job = w->store->Submit(task.str(), "", {}).job.id;
    w->store->ClaimNext();
    w->store->Finish(w->job, server::JobState::kSucceeded, solved.result->dump(), "",
                     springtune::proto::ListFieldsOf(*solved.result));
    return w;
  }();
  return *world;
}

void Substitute(std::string* text, const std::string& what, const std::string& with) {
  if (with.empty()) return;
  for (std::size_t at = text->find(what); at != std::string::npos;
       at = text->find(what, at + with.size())) {
    text->replace(at, what.size(), with);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  World& world = TheWorld();
  std::vector<std::string> frames;
  std::stringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(lines, line) && frames.size() < 64;) frames.push_back(line);
  if (frames.empty()) return 0;

  const auto first = driver::ParseDriverMessage(frames[0]);
  if (!first.ok()) {
    if (!first.error || first.error->code.empty()) std::abort();
    return 0;  // the session answers `rejected` and closes
  }
  const auto* hello = std::get_if<driver::Hello>(&*first.message);
  if (hello == nullptr) return 0;
  server::DriverHub hub(*world.store, {});
  auto link = std::make_shared<RecordingLink>();
  if (hub.Register(*hello, link)) return 0;
  const auto job = world.store->Get(world.job);
  if (!job) std::abort();
  const server::DispatchOutcome dispatched = hub.Dispatch(*job, hello->name, 1);
  if (dispatched.result != server::DispatchResult::kDispatched && dispatched.message.empty()) {
    std::abort();
  }
  for (std::size_t i = 1; i < frames.size(); ++i) {
    std::string text = frames[i];
    Substitute(&text, "EXEC", dispatched.execution);
    const auto parsed = driver::ParseDriverMessage(text);
    if (!parsed.ok()) {
      if (!parsed.error || parsed.error->code.empty()) std::abort();
      hub.Unregister(hello->name, link.get(), "it broke the protocol");
      break;
    }
    hub.OnMessage(hello->name, *parsed.message);
  }
  hub.List();
  return 0;
}
