// Where the SDK's events go (driver_event.hpp): the program's callback, or stderr. Events come
// from the connection's thread and the execution thread; the log lets one through at a time,
// so a callback needs no locking of its own. Private to the SDK.
#pragma once

#include <mutex>
#include <string>

#include "springtune/drivers/driver_event.hpp"

namespace springtune::drivers::detail {

class EventLog {
 public:
  EventLog(DriverEventCallback callback, std::string name);

  // Never throws: an exception of the callback is swallowed (it must not end a connection).
  void Emit(const DriverEvent& event);
  void Emit(DriverEventKind kind, std::string message, std::string execution = {},
            std::string code = {});

 private:
  std::mutex mutex_;
  DriverEventCallback callback_;
  std::string name_;
};

}  // namespace springtune::drivers::detail
