// The daemon commands of the springtune CLI (contract.md "Programs"): submit, status, result,
// cancel, list, watch and health, each one call of the client library (client.hpp) printed as
// JSON on standard output. Errors are the contract's error document on standard error, as for
// `springtune solve`, and the exit code says whose fault it was: 2 the task (a 400 answer, or
// a job that failed as `infeasible`, which solve also calls the task's fault) or the usage, 1
// the job, the daemon or the connection, 3 the result of a job that has not finished yet (so a
// script can poll without mistaking "not yet" for "failed").
#pragma once

#include <cstddef>
#include <cstdio>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "output_format.hpp"
#include "solve_command.hpp"

namespace springtune::client {

inline constexpr int kExitFailed = kExitSolverFailed;  // the job, the daemon or the connection
inline constexpr int kExitNotFinished = 3;

inline constexpr const char* kDefaultServer = "http://127.0.0.1:8080";

struct RemoteArgs {
  std::string command;  // submit, status, result, cancel, list, watch, health, dispatch,
                        // execution, drivers
  std::string operand;  // submit: TASK.json or "-"; status, result, cancel, watch: the job id
  std::string server;
  std::string token;
  bool wait = false;            // submit --wait, dispatch --wait
  std::string idempotency_key;  // submit --idempotency-key
  int limit = 0;                // list --limit; 0: the server's default
  std::string before;           // list --before
  std::string driver;           // dispatch --driver
  int cycles = 1;               // dispatch --cycles
  std::string springs;          // dispatch --springs: a set's name or a JSON array
  // --format (result, list, execution, executions, telemetry, submit/dispatch --wait); unset:
  // summary on a terminal, JSON otherwise. telemetry --csv is --format csv.
  std::optional<OutputFormat> format;
  bool help = false;  // -h or --help anywhere
};

// Where a command reads and writes; the terminal facts decide the progress display.
struct RemoteIo {
  std::FILE* input;  // `submit -` reads the task here
  std::ostream& out;
  std::ostream& err;
  bool err_is_terminal = false;
  std::size_t columns = 80;
  bool out_is_terminal = false;  // the default --format: summary on a terminal, else json
};

bool IsRemoteCommand(std::string_view command);
// Every command of the CLI, for "did you mean".
const std::vector<std::string>& CommandNames();

// `args` from the command on ("submit", "task.json", "--wait"). Options may come anywhere
// after the command, as `--name VALUE` or `--name=VALUE`. The defaults of --server and --token
// come from the caller (main: SPRINGTUNE_SERVER, SPRINGTUNE_TOKEN). nullopt, with *why set, on
// bad usage.
std::optional<RemoteArgs> ParseRemoteArgs(const std::vector<std::string>& args,
                                          const std::string& default_server,
                                          const std::string& default_token, std::string* why);

int RunRemote(const RemoteArgs& args, const RemoteIo& io);

}  // namespace springtune::client
