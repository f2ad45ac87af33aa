// The OpenAPI 3.0.3 document of the daemon's HTTP API (server/API.md): every call, the bearer
// security scheme, and the task, result and error documents of proto/README.md as schemas. The
// source of truth is proto/openapi.json; the build compiles its text into the library, so that
// `GET /v1/openapi.json` serves exactly the file (tests/proto/openapi_test.cpp checks it against
// the examples and the solver's real result documents).
#pragma once

#include <string>

namespace springtune::proto {

// The text of proto/openapi.json, byte for byte (UTF-8 JSON).
const std::string& OpenApiDocument();

}  // namespace springtune::proto
