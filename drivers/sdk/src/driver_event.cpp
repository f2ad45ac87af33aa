// The names of the driver events (driver_event.hpp), as a log prints them.
#include "springtune/drivers/driver_event.hpp"

namespace springtune::drivers {

const char* ToString(DriverEventKind kind) {
  switch (kind) {
    case DriverEventKind::kConnecting:
      return "connecting";
    case DriverEventKind::kConnected:
      return "connected";
    case DriverEventKind::kRejected:
      return "rejected";
    case DriverEventKind::kDisconnected:
      return "disconnected";
    case DriverEventKind::kReconnecting:
      return "reconnecting";
    case DriverEventKind::kDispatchAccepted:
      return "dispatch_accepted";
    case DriverEventKind::kDispatchRefused:
      return "dispatch_refused";
    case DriverEventKind::kExecutionFinished:
      return "execution_finished";
    case DriverEventKind::kExecutionFailed:
      return "execution_failed";
    case DriverEventKind::kExecutionStopped:
      return "execution_stopped";
    case DriverEventKind::kIgnoredMessage:
      return "ignored_message";
    case DriverEventKind::kWarning:
      return "warning";
  }
  return "unknown";
}

}  // namespace springtune::drivers
