// What the SDK tells the driver program while it runs (driver_client.hpp): one event per thing
// a person at the arm wants to see in the log — connected, rejected, reconnecting in N s, a
// dispatch accepted or refused, an execution's end, a daemon message that was ignored. Every
// event carries a complete one-line `message`, so a program that only prints lines needs
// nothing else; the other fields are for a program that reacts (a status light, a counter).
#pragma once

#include <functional>
#include <string>

namespace springtune::drivers {

enum class DriverEventKind {
  kConnecting,         // an attempt starts (message names the URL)
  kConnected,          // the daemon welcomed the driver
  kRejected,           // the daemon rejected the hello, or the upgrade (401/403); Run ends
  kDisconnected,       // the connection ended or could not be made (message says why)
  kReconnecting,       // the next attempt is in delay_s
  kDispatchAccepted,   // a dispatch passed the arm's checks; the run starts
  kDispatchRefused,    // a dispatch was refused (code)
  kExecutionFinished,  // the report was sent
  kExecutionFailed,    // `failed` was sent (the arm's failure, Stop())
  kExecutionStopped,   // the daemon's abort or a dropped connection stopped the arm; nothing sent
  kIgnoredMessage,     // a daemon message that did not parse or did not fit the state
  kWarning,            // anything else worth a line (telemetry dropped, an invalid batch)
};

const char* ToString(DriverEventKind kind);

struct DriverEvent {
  DriverEventKind kind = DriverEventKind::kWarning;
  std::string message;    // one line for people, complete
  std::string execution;  // the execution concerned, when one is
  std::string code;       // kRejected, kDispatchRefused: the protocol's code
  double delay_s = 0.0;   // kReconnecting
};

// Called on the SDK's threads (never two at once); should return quickly.
using DriverEventCallback = std::function<void(const DriverEvent&)>;

}  // namespace springtune::drivers
