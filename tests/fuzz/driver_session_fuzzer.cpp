// libFuzzer target: what the daemon does with the text messages of an arm driver's WebSocket
// session, without the socket. Every frame goes into DriverConnectionState, the session's own
// decisions (driver_connection_state.hpp), and its actions are carried out as DriverSession
// carries them out: the hello registered with a real DriverHub, later messages into
// DriverHub::OnMessage, which writes the execution, its telemetry and its report to a real
// SQLite store, a protocol break unregistering the driver and closing. Once the driver is
// registered, a stored succeeded job (examples/table2_sea_j1.json, solved once) is dispatched to
// it. The input is one frame a line; EXEC in a frame stands for the dispatched execution's id
// (random, so the fuzzer could not guess it). Seeded from tests/fuzz/corpus/session.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "driver_connection_state.hpp"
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

// The session's side of one connection: DriverSession::Apply without the socket.
struct Session {
  server::DriverHub& hub;
  std::shared_ptr<RecordingLink> link;
  server::DriverConnectionState connection;
  bool closed = false;

  void Apply(server::DriverConnectionActions actions) {
    for (server::DriverConnectionAction& action : actions) {
      if (auto* send = std::get_if<server::SendToDriver>(&action)) {
        link->Send(std::move(send->text));
      } else if (const auto* hello = std::get_if<server::RegisterDriver>(&action)) {
        const auto rejected = hub.Register(hello->hello, link);
        Apply(connection.OnRegistered(rejected, hub.Welcome()));
      } else if (const auto* deliver = std::get_if<server::DeliverToHub>(&action)) {
        hub.OnMessage(deliver->name, deliver->message);
      } else if (const auto* leave = std::get_if<server::UnregisterDriver>(&action)) {
        hub.Unregister(leave->name, link.get(), leave->why);
      } else if (std::holds_alternative<server::CloseDriverConnection>(action)) {
        closed = true;
      } else if (const auto* malformed = std::get_if<server::LogMalformedFrame>(&action)) {
        if (malformed->error.code.empty()) std::abort();  // every refusal names its code
      }
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  World& world = TheWorld();
  std::vector<std::string> frames;
  std::stringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  for (std::string line; std::getline(lines, line) && frames.size() < 64;) frames.push_back(line);
  if (frames.empty()) return 0;

  server::DriverHub hub(*world.store, {});
  Session session{hub, std::make_shared<RecordingLink>(), {}};
  std::optional<server::DispatchOutcome> dispatched;
  for (const std::string& frame : frames) {
    if (session.closed) break;
    std::string text = frame;
    if (dispatched) Substitute(&text, "EXEC", dispatched->execution);
    session.Apply(session.connection.OnText(text));
    if (!dispatched && !session.connection.name().empty()) {
      const auto job = world.store->Get(world.job);
      if (!job) std::abort();
      dispatched = hub.Dispatch(*job, session.connection.name(), 1);
      if (dispatched->result != server::DispatchResult::kDispatched &&
          dispatched->message.empty()) {
        std::abort();
      }
    }
  }
  session.Apply(session.connection.OnEnded("the input ended"));
  hub.List();
  return 0;
}
