// Delivering the SDK's events (event_log.hpp).
#include "event_log.hpp"

#include <iostream>
#include <utility>

namespace springtune::drivers::detail {

EventLog::EventLog(DriverEventCallback callback, std::string name)
    : callback_(std::move(callback)), name_(std::move(name)) {}

void EventLog::Emit(const DriverEvent& event) {
  try {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (callback_) {
      callback_(event);
    } else {
      std::cerr << "springtune driver " << name_ << ": " << event.message << '\n';
    }
  } catch (...) {  // NOLINT(bugprone-empty-catch): a log line is not worth a connection
  }
}

void EventLog::Emit(DriverEventKind kind, std::string message, std::string execution,
                    std::string code) {
  DriverEvent event;
  event.kind = kind;
  event.message = std::move(message);
  event.execution = std::move(execution);
  event.code = std::move(code);
  Emit(event);
}

}  // namespace springtune::drivers::detail
