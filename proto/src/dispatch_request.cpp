// The body of POST /v1/jobs/{id}/dispatch (driver_protocol.hpp, ReadDispatchRequest).
#include <cstdint>
#include <exception>
#include <new>
#include <optional>
#include <string>
#include <utility>

#include "json_reader.hpp"
#include "json_text.hpp"
#include "springtune/proto/driver_protocol.hpp"

namespace springtune::proto::driver {
namespace {

using nlohmann::json;
using proto::detail::Expect;
using proto::detail::Fail;
using proto::detail::ObjectReader;

constexpr const char* kShape = "{\"driver\": NAME, \"cycles\": N, \"springs\": S}";

DispatchRequest Read(const json& body) {
  if (!body.is_object()) {
    Fail("parse_error", "", std::string("the body must be a JSON object ") + kShape);
  }
  const ObjectReader r(body, "", {"driver", "cycles", "springs"});
  DispatchRequest request;
  const json* driver = r.Find("driver");
  if (driver == nullptr) Fail("missing_field", "/driver", "/driver: the driver's name is required");
  if (!driver->is_string() || driver->get<std::string>().empty()) {
    Fail("type_error", "/driver",
         "/driver: expected a driver name, got " + proto::detail::Describe(*driver));
  }
  request.driver = driver->get<std::string>();
  if (const json* cycles = r.Find("cycles")) {
    const std::int64_t n = proto::detail::ReadInteger(*cycles, "/cycles");
    Expect(n >= 1 && n <= kMaxCycles, "/cycles",
           "an integer in [1, " + std::to_string(kMaxCycles) + "]", std::to_string(n));
    request.cycles = static_cast<int>(n);
  }
  if (const json* springs = r.Find("springs")) {
    Parsed<SpringChoice> choice = ReadSpringChoice(*springs);
    if (!choice.ok()) throw proto::detail::Failure{std::move(*choice.error)};
    request.springs = std::move(*choice.message);
  }
  return request;
}

}  // namespace

Parsed<DispatchRequest> ReadDispatchRequest(const std::string& text) {
  Parsed<DispatchRequest> parsed;
  try {
    json body;
    if (std::optional<Error> malformed = proto::detail::ParseJsonText(text, &body)) {
      parsed.error = std::move(*malformed);
      return parsed;
    }
    parsed.message = Read(body);
  } catch (const proto::detail::Failure& failure) {
    parsed.error = failure.error;
  } catch (const std::bad_alloc&) {
    parsed.error = Error{"too_large", "the body does not fit in memory", ""};
  } catch (const std::exception& e) {
    parsed.error =
        Error{"invalid_value", std::string("the body could not be read: ") + e.what(), ""};
  }
  return parsed;
}

}  // namespace springtune::proto::driver
