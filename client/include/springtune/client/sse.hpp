// An incremental parser of the Server-Sent Events framing (WHATWG HTML "Server-sent events",
// §9.2.6 "Interpreting an event stream"), the format of `GET /v1/jobs/{id}/events`
// (server/API.md). Bytes go in as they come off the socket, split anywhere, even between the CR
// and the LF of one line end; complete events come out. Lines end with CRLF, LF or CR; a line
// `field: value` sets a field (one space after the colon is dropped), `data` lines accumulate
// joined by "\n", a line starting with ':' is a comment (the server's `: keep-alive`), unknown
// fields are ignored, and a blank line dispatches the event, unless it has no data. A UTF-8 BOM
// at the start is skipped. Bytes after the last blank line are not an event (the spec discards
// an unterminated event at the end of the stream). A line or an event longer than the limit
// stops the parser, so that a peer that never sends a line end cannot take all memory.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

namespace springtune::client {

struct SseEvent {
  std::string type = "message";  // the `event` field; "message" when the event had none
  std::string data;              // the `data` lines, joined by "\n"
  std::string id;                // the last `id` field seen in the stream so far
};

class SseParser {
 public:
  enum class Status { kOk, kStopped, kTooLong };
  // Return false to stop: the parser then ignores the rest of what it is fed.
  using Handler = std::function<bool(const SseEvent&)>;

  explicit SseParser(std::size_t max_event_bytes = 1 << 20) : max_event_bytes_(max_event_bytes) {}

  // Parses `bytes`, calling `handler` once per complete event, in order. kStopped once the
  // handler returned false, kTooLong once a line or an event passed the limit; both are final.
  Status Feed(std::string_view bytes, const Handler& handler);

  std::size_t comments() const { return comments_; }

 private:
  // false when the handler stopped.
  bool ProcessLine(std::string_view line, const Handler& handler);

  std::size_t max_event_bytes_;
  Status status_ = Status::kOk;
  std::string line_;
  bool after_cr_ = false;  // the last byte was a CR: an LF next ends nothing more
  bool first_line_ = true;
  std::string type_;
  std::string data_;
  std::string last_id_;
  std::size_t comments_ = 0;
};

}  // namespace springtune::client
