// Private to proto: what the driver-message readers and the dispatch of a job share in failing
// (driver_message_readers.cpp, job_dispatch.cpp): the entry-point guard that turns every
// failure into the error of a Parsed, and the wording of count errors.
#pragma once

#include <cstddef>
#include <exception>
#include <new>
#include <string>

#include "json_reader.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::proto::driver {

inline std::string Plural(std::size_t n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

[[noreturn]] inline void FailTooLarge(const std::string& path, std::size_t limit, const char* what,
                                      std::size_t got) {
  detail::Fail("too_large", path,
               path + ": expected at most " + std::to_string(limit) + " " + what + ", got " +
                   std::to_string(got));
}

// Runs `read`; whatever it throws becomes the error of the result, so nothing escapes an entry
// point.
template <typename Message, typename Read>
Parsed<Message> Guard(Read&& read) {
  Parsed<Message> parsed;
  try {
    parsed.message = read();
  } catch (const detail::Failure& failure) {
    parsed.error = failure.error;
  } catch (const std::bad_alloc&) {
    parsed.error = Error{"too_large", "the message does not fit in memory", ""};
  } catch (const std::exception& e) {
    parsed.error =
        Error{"invalid_value", std::string("the message could not be read: ") + e.what(), ""};
  } catch (...) {
    parsed.error = Error{"invalid_value", "the message could not be read", ""};
  }
  return parsed;
}

}  // namespace springtune::proto::driver
