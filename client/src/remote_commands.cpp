// The daemon commands (remote_commands.hpp): parse the arguments, make one call, print.
#include "remote_commands.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>
#include <utility>

#include "progress_display.hpp"
#include "springtune/client/client.hpp"
#include "springtune/proto/error.hpp"

namespace springtune::client {
namespace {

using nlohmann::json;

// A watch that breaks (the daemon restarted, a proxy cut an idle stream) is taken up again:
// the stream starts over with the job's current state, so nothing is lost but time.
constexpr int kMaxRewatch = 3;
constexpr std::chrono::seconds kRewatchPause{1};

void Print(std::ostream& os, const json& doc) {
  // replace: a document must always print, even around text that is not UTF-8.
  os << doc.dump(2, ' ', false, json::error_handler_t::replace) << '\n';
  os.flush();
}

int ReportError(std::ostream& err, int exit_code, const std::string& code,
                const std::string& message, const std::string& path = "") {
  Print(err, proto::ErrorDocument({code, message, path}));
  return exit_code;
}

// The task's fault or the usage's (2), else the daemon's or the connection's (1). 413: the
// task is too large, as much the task's fault as an invalid one.
int ExitFor(const ClientError& error) {
  if (error.http_status == 400 || error.http_status == 413) return kExitInvalid;
  if (error.http_status == 0 && (error.code == kBadUrl || error.code == kInvalidArgument)) {
    return kExitInvalid;
  }
  return kExitFailed;
}

int Report(std::ostream& err, const ClientError& error) {
  json doc = proto::ErrorDocument({error.code, error.message, error.path});
  // The contract's three fields, and the id that finds the request in the daemon's log.
  if (!error.request_id.empty()) doc["error"]["request_id"] = error.request_id;
  Print(err, doc);
  return ExitFor(error);
}

std::string StringMember(const json& object, const char* name) {
  if (!object.is_object()) return "";
  const auto it = object.find(name);
  return it != object.end() && it->is_string() ? it->get<std::string>() : std::string();
}

// A failed job's error ({"code", "message", "path"}) as the error document. `infeasible` is
// the task's fault, as in `springtune solve` (proto/README.md), so that `submit --wait` can
// stand in for solve; every other failure is the job's.
int ReportFailedJob(std::ostream& err, const json& error, const std::string& id) {
  std::string code = StringMember(error, "code");
  std::string message = StringMember(error, "message");
  if (code.empty()) code = kBadResponse;
  if (message.empty()) message = "job " + id + " failed (" + code + ")";
  return ReportError(err, code == "infeasible" ? kExitInvalid : kExitFailed, code, message,
                     StringMember(error, "path"));
}

int ReportCancelled(std::ostream& err, const std::string& id) {
  return ReportError(err, kExitFailed, "cancelled", "job " + id + " was cancelled");
}

OutputFormat FormatOf(const RemoteArgs& args, const RemoteIo& io) {
  return args.format.value_or(io.out_is_terminal ? OutputFormat::kSummary : OutputFormat::kJson);
}

// A document in the chosen format: JSON as it is, else the summary or CSV of its kind.
void PrintAs(const RemoteIo& io, OutputFormat format, const json& doc,
             std::string (*summary)(const json&), std::string (*csv)(const json&)) {
  if (format == OutputFormat::kJson || (format == OutputFormat::kSummary && summary == nullptr) ||
      (format == OutputFormat::kCsv && csv == nullptr)) {
    Print(io.out, doc);
    return;
  }
  io.out << (format == OutputFormat::kSummary ? summary(doc) : csv(doc));
  io.out.flush();
}

// Table IV from one job: measured against predicted per spring set.
std::string ExecutionsSummary(const json& doc) {
  std::string out;
  for (const json& e : doc.value("executions", json::array())) {
    out += ExecutionSummary(e) + "\n";
  }
  return out.empty() ? "no executions\n" : out;
}

// What `result` and `submit --wait` print for a job.
int ReportResult(const JobResult& job, const std::string& id, const RemoteIo& io,
                 OutputFormat format = OutputFormat::kJson) {
  if (job.status == "succeeded") {
    PrintAs(io, format, job.result, ResultSummary, TrajectoryCsv);
    return kExitOk;
  }
  if (job.status == "failed") return ReportFailedJob(io.err, job.error, id);
  if (job.status == "cancelled") return ReportCancelled(io.err, id);
  return ReportError(io.err, kExitNotFinished, "not_finished",
                     "job " + id + " is " + job.status + ", not finished yet; `springtune watch " +
                         id + "` follows it to the end");
}

bool IsTransient(const ClientError& error) {
  return error.http_status == 0 &&
         (error.code == kTimeout || error.code == kTransportError || error.code == kUnreachable);
}

// Follows the job's events on `display` until it is final; the data of the last state event.
Outcome<json> Follow(Client& client, const std::string& id, ProgressDisplay& display) {
  json last_state;
  for (int broken = 0;; ++broken) {
    const Outcome<WatchSummary> watch =
        client.Watch(id, [&](const std::string& event, const json& data) {
          if (event == "state") last_state = data;
          display.OnEvent(event, data);
          return true;
        });
    if (watch && watch->finished()) return last_state;
    if (!watch && !IsTransient(watch.error())) return watch.error();
    const std::string why = watch ? "the event stream of job " + id + " ended before the job did"
                                  : watch.error().message;
    if (broken == kMaxRewatch) {
      return ClientError{0, watch ? kTransportError : watch.error().code,
                         why + " (" + std::to_string(kMaxRewatch + 1) + " times)", ""};
    }
    display.Note(why + "; watching again");
    std::this_thread::sleep_for(kRewatchPause);
  }
}

int Submit(Client& client, const RemoteArgs& args, const RemoteIo& io) {
  proto::Error error;
  const std::optional<std::string> task = ReadTaskText(args.operand, io.input, &error);
  if (!task) return ReportError(io.err, kExitInvalid, error.code, error.message, error.path);
  const Outcome<JobRef> job = client.Submit(*task, args.idempotency_key);
  if (!job) return Report(io.err, job.error());
  if (!args.wait) {
    Print(io.out, job->document);
    return kExitOk;
  }
  ProgressDisplay display(io.err, io.err_is_terminal, io.columns);
  display.Note("submitted job " + job->id + " to " + client.server().ToString());
  const Outcome<json> last = Follow(client, job->id, display);
  display.Finish();
  if (!last) return Report(io.err, last.error());
  const Outcome<JobResult> result = client.Result(job->id);
  if (!result) return Report(io.err, result.error());
  return ReportResult(*result, job->id, io, FormatOf(args, io));
}

int Watch(Client& client, const RemoteArgs& args, const RemoteIo& io) {
  ProgressDisplay display(io.err, io.err_is_terminal, io.columns);
  const Outcome<json> last = Follow(client, args.operand, display);
  display.Finish();
  if (!last) return Report(io.err, last.error());
  Print(io.out, *last);
  const std::string status = StringMember(*last, "status");
  if (status == "failed")
    return ReportFailedJob(io.err, last->value("error", json()), args.operand);
  if (status == "cancelled") return ReportCancelled(io.err, args.operand);
  return kExitOk;
}

// A call whose answer is printed as it is.
template <typename T, typename Document>
int PrintOrReport(const Outcome<T>& outcome, const RemoteIo& io, Document document) {
  if (!outcome) return Report(io.err, outcome.error());
  Print(io.out, document(*outcome));
  return kExitOk;
}

std::optional<RemoteArgs> Fail(std::string* why, std::string message) {
  *why = std::move(message);
  return std::nullopt;
}

}  // namespace

bool IsRemoteCommand(std::string_view command) {
  return command == "submit" || command == "status" || command == "result" || command == "cancel" ||
         command == "list" || command == "watch" || command == "health" || command == "dispatch" ||
         command == "execution" || command == "drivers" || command == "telemetry" ||
         command == "task" || command == "executions";
}

const std::vector<std::string>& CommandNames() {
  static const std::vector<std::string> names = {
      "solve",  "help",    "submit",   "status",    "result",     "cancel",    "list", "watch",
      "health", "drivers", "dispatch", "execution", "executions", "telemetry", "task"};
  return names;
}

std::optional<RemoteArgs> ParseRemoteArgs(const std::vector<std::string>& args,
                                          const std::string& default_server,
                                          const std::string& default_token, std::string* why) {
  RemoteArgs parsed;
  parsed.command = args.empty() ? std::string() : args[0];
  parsed.server = default_server.empty() ? kDefaultServer : default_server;
  parsed.token = default_token;
  const std::string& command = parsed.command;
  std::vector<std::string> operands;
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "-h" || arg == "--help") {
      parsed.help = true;
      continue;
    }
    if (arg.size() < 2 || arg[0] != '-') {  // "-" is standard input, an operand
      operands.push_back(arg);
      continue;
    }
    std::string name = arg;
    std::optional<std::string> value;
    if (const std::size_t eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
    }
    const auto take = [&]() -> bool {
      if (value) return true;
      if (i + 1 >= args.size()) return false;
      value = args[++i];
      return true;
    };
    if (name == "--csv" && command == "telemetry") {
      parsed.format = OutputFormat::kCsv;
      continue;
    }
    const bool flag = name == "--wait" && (command == "submit" || command == "dispatch");
    const bool formatted = command == "result" || command == "list" || command == "execution" ||
                           command == "executions" || command == "telemetry" ||
                           command == "submit" || command == "dispatch";
    const bool valued = name == "--server" || name == "--token" ||
                        (name == "--format" && formatted) ||
                        ((name == "--driver" || name == "--cycles" || name == "--springs") &&
                         command == "dispatch") ||
                        (name == "--idempotency-key" && command == "submit") ||
                        ((name == "--limit" || name == "--before") && command == "list");
    if (flag) {
      if (value) return Fail(why, "--wait takes no value");
      parsed.wait = true;
      continue;
    }
    if (!valued) {
      std::string message = "unknown option \"";
      message += arg;
      message += "\" of ";
      message += command;
      return Fail(why, std::move(message));
    }
    if (!take()) return Fail(why, name + " needs a value");
    if (name == "--server") {
      parsed.server = *value;
    } else if (name == "--token") {
      parsed.token = *value;
    } else if (name == "--idempotency-key") {
      if (value->empty()) return Fail(why, "--idempotency-key needs a non-empty key");
      parsed.idempotency_key = *value;
    } else if (name == "--format") {
      parsed.format = ParseOutputFormat(*value);
      if (!parsed.format) {
        return Fail(why, "--format needs json, summary or csv, got \"" + *value + "\"");
      }
    } else if (name == "--springs") {
      if (value->empty()) return Fail(why, "--springs needs a spring set or a JSON array");
      parsed.springs = *value;
    } else if (name == "--driver") {
      if (value->empty()) return Fail(why, "--driver needs a driver name");
      parsed.driver = *value;
    } else if (name == "--cycles") {
      std::size_t used = 0;
      int cycles = 0;
      try {
        cycles = std::stoi(*value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value->size() || cycles < 1 || cycles > 100000) {
        return Fail(why, "--cycles needs an integer in [1, 100000], got \"" + *value + "\"");
      }
      parsed.cycles = cycles;
    } else if (name == "--before") {
      if (value->empty()) return Fail(why, "--before needs a job id");
      parsed.before = *value;
    } else {  // --limit
      std::size_t used = 0;
      int limit = 0;
      try {
        limit = std::stoi(*value, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != value->size() || limit < 1) {
        return Fail(why, "--limit needs a positive integer, got \"" + *value + "\"");
      }
      parsed.limit = limit;
    }
  }
  if (parsed.help) return parsed;

  const bool takes_id = command == "status" || command == "result" || command == "cancel" ||
                        command == "watch" || command == "dispatch" || command == "execution" ||
                        command == "telemetry" || command == "task" || command == "executions";
  if (command == "dispatch" && parsed.driver.empty()) {
    return Fail(why, "dispatch needs --driver NAME (see springtune drivers)");
  }
  if (command == "submit" && operands.size() != 1) {
    return Fail(why, "submit takes exactly one task file (or - for standard input)");
  }
  if (takes_id && operands.size() != 1) {
    const bool execution = command == "execution" || command == "telemetry";
    return Fail(why, command + " takes exactly one " + (execution ? "execution" : "job") + " id");
  }
  if ((command == "list" || command == "health" || command == "drivers") && !operands.empty()) {
    return Fail(why, command + " takes no arguments, got \"" + operands[0] + "\"");
  }
  if (!operands.empty()) parsed.operand = operands[0];
  return parsed;
}

int RunRemote(const RemoteArgs& args, const RemoteIo& io) {
  ClientOptions options;
  options.server = args.server;
  options.token = args.token;
  Outcome<Client> created = Client::Create(std::move(options));
  if (!created) return Report(io.err, created.error());
  Client& client = *created;
  const std::string& command = args.command;

  if (command == "submit") return Submit(client, args, io);
  if (command == "watch") return Watch(client, args, io);
  if (command == "status") {
    return PrintOrReport(client.GetJob(args.operand), io, [](const json& doc) { return doc; });
  }
  const OutputFormat format = FormatOf(args, io);
  if (command == "result") {
    const Outcome<JobResult> job = client.Result(args.operand);
    if (!job) return Report(io.err, job.error());
    return ReportResult(*job, args.operand, io, format);
  }
  if (command == "task") {
    const Outcome<std::string> task = client.GetTask(args.operand);
    if (!task) return Report(io.err, task.error());
    io.out << *task;  // as submitted: `springtune task ID > task.json` edits and resubmits it
    io.out.flush();
    return kExitOk;
  }
  if (command == "executions") {
    const Outcome<json> list = client.Executions(args.operand);
    if (!list) return Report(io.err, list.error());
    PrintAs(io, format, *list, ExecutionsSummary, nullptr);
    return kExitOk;
  }
  if (command == "telemetry") {
    const Outcome<json> telemetry = client.Telemetry(args.operand);
    if (!telemetry) return Report(io.err, telemetry.error());
    PrintAs(io, format, *telemetry, TelemetrySummary, TelemetryCsv);
    return kExitOk;
  }
  if (command == "cancel") {
    return PrintOrReport(client.Cancel(args.operand), io,
                         [](const JobRef& ref) { return ref.document; });
  }
  if (command == "list") {
    const Outcome<JobPage> page = client.List(args.limit, args.before);
    if (!page) return Report(io.err, page.error());
    PrintAs(io, format, page->document, JobListSummary, JobListCsv);
    return kExitOk;
  }
  if (command == "drivers") {
    return PrintOrReport(client.Drivers(), io, [](const json& doc) { return doc; });
  }
  if (command == "execution") {
    const Outcome<json> doc = client.GetExecution(args.operand);
    if (!doc) return Report(io.err, doc.error());
    PrintAs(io, format, *doc, ExecutionSummary, ExecutionCsv);
    return kExitOk;
  }
  if (command == "dispatch") {
    json springs;
    if (!args.springs.empty()) {
      springs =
          args.springs[0] == '[' ? json::parse(args.springs, nullptr, false) : json(args.springs);
      if (springs.is_discarded()) {
        return ReportError(io.err, kExitInvalid, "usage",
                           "--springs: not a JSON array: " + args.springs);
      }
    }
    const Outcome<json> sent = client.Dispatch(args.operand, args.driver, args.cycles, springs);
    if (!sent) return Report(io.err, sent.error());
    if (!args.wait) {
      Print(io.out, *sent);
      return kExitOk;
    }
    // Poll the execution until the driver has run it (or refused it, or gone away).
    const std::string execution = sent->value("execution", "");
    while (true) {
      const Outcome<json> doc = client.GetExecution(execution);
      if (!doc) return Report(io.err, doc.error());
      const std::string status = doc->value("status", "");
      if (status == "completed" || status == "refused" || status == "aborted") {
        PrintAs(io, format, *doc, ExecutionSummary, ExecutionCsv);
        if (status == "completed") return kExitOk;
        return ReportError(io.err, kExitFailed, status, doc->value("reason", status));
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  if (command == "health") {
    const Outcome<HealthReport> health = client.Health();
    if (!health) return Report(io.err, health.error());
    Print(io.out, health->document);
    // Draining is an answer, but not "can take work": scripts waiting for a ready daemon
    // must not go on.
    return health->ok() ? kExitOk : kExitFailed;
  }
  return ReportError(io.err, kExitInvalid, "usage", "unknown command \"" + command + "\"");
}

}  // namespace springtune::client
