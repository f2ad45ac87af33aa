// The Server-Sent Events framing (sse.hpp), following the WHATWG steps one for one.
#include "springtune/client/sse.hpp"

namespace springtune::client {

SseParser::Status SseParser::Feed(std::string_view bytes, const Handler& handler) {
  for (std::size_t i = 0; i < bytes.size() && status_ == Status::kOk; ++i) {
    const char c = bytes[i];
    if (c == '\n' && after_cr_) {  // the LF of a CRLF whose CR ended the line already
      after_cr_ = false;
      continue;
    }
    after_cr_ = c == '\r';
    if (c == '\r' || c == '\n') {
      if (!ProcessLine(line_, handler)) status_ = Status::kStopped;
      line_.clear();
      continue;
    }
    line_ += c;
    if (line_.size() + data_.size() > max_event_bytes_) status_ = Status::kTooLong;
  }
  return status_;
}

bool SseParser::ProcessLine(std::string_view line, const Handler& handler) {
  if (first_line_) {
    first_line_ = false;
    constexpr std::string_view kBom = "\xEF\xBB\xBF";
    if (line.substr(0, kBom.size()) == kBom) line.remove_prefix(kBom.size());
  }
  if (line.empty()) {  // dispatch
    if (data_.empty()) {
      type_.clear();
      return true;
    }
    SseEvent event;
    if (!type_.empty()) event.type = type_;
    event.data = data_.substr(0, data_.size() - 1);  // every data line added a "\n"
    event.id = last_id_;
    type_.clear();
    data_.clear();
    return handler(event);
  }
  if (line.front() == ':') {
    ++comments_;
    return true;
  }
  const std::size_t colon = line.find(':');
  const std::string_view field = line.substr(0, colon);
  std::string_view value;
  if (colon != std::string_view::npos) {
    value = line.substr(colon + 1);
    if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  }
  if (field == "event") {
    type_ = std::string(value);
  } else if (field == "data") {
    data_.append(value);
    data_ += '\n';
  } else if (field == "id") {
    if (value.find('\0') == std::string_view::npos) last_id_ = std::string(value);
  }
  // `retry` and unknown fields: nothing to do for a client that does not reconnect by itself.
  return true;
}

}  // namespace springtune::client
