// The SAX document builder of json_text.hpp.
#include "json_text.hpp"

#include <cmath>
#include <exception>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "json_reader.hpp"
#include "springtune/proto/task.hpp"

namespace springtune::proto::detail {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxMessageBytes = 400;

// Builds the document like nlohmann's DOM parser, one frame per open object or array.
class DocumentBuilder {
 public:
  explicit DocumentBuilder(json* root) : root_(root) {}

  bool null() { return Put(nullptr); }
  bool boolean(bool v) { return Put(v); }
  bool number_integer(json::number_integer_t v) { return Put(v); }
  bool number_unsigned(json::number_unsigned_t v) { return Put(v); }
  bool number_float(json::number_float_t v, const json::string_t& text) {
    if (!std::isfinite(v)) return Refuse("invalid_value", "a finite number", text);
    return Put(v);
  }
  bool string(json::string_t& v) { return Put(std::move(v)); }
  bool binary(json::binary_t& v) { return Put(json::binary(std::move(v))); }
  bool start_object(std::size_t /*elements*/) { return Open(json::object()); }
  bool start_array(std::size_t /*elements*/) { return Open(json::array()); }
  bool end_object() { return Close(); }
  bool end_array() { return Close(); }
  bool key(json::string_t& k) {
    Frame& top = frames_.back();
    top.slot = &(*top.value)[k];
    top.key = std::move(k);
    return true;
  }

  bool parse_error(std::size_t position, const std::string& last_token,
                   const nlohmann::detail::exception& ex) {
    if (ex.id == 406) {  // "number overflow": a literal beyond the range of a double
      return Refuse("invalid_value", "a finite number", last_token);
    }
    std::string what = ex.what();
    const std::size_t tag = what.find("] ");  // drop "[json.exception.parse_error.101] "
    if (tag != std::string::npos) what.erase(0, tag + 2);
    if (what.size() > kMaxMessageBytes) what = what.substr(0, kMaxMessageBytes) + "...";
    error_ = Error{"parse_error",
                   "malformed JSON at byte " + std::to_string(position) + ": " + what, ""};
    return false;
  }

  std::optional<Error>& error() { return error_; }

 private:
  struct Frame {
    json* value;
    json* slot = nullptr;  // objects: the member the next value goes to
    std::string key;
  };

  json* Slot() {
    if (frames_.empty()) return root_;
    Frame& top = frames_.back();
    if (top.value->is_object()) return top.slot;
    top.value->push_back(nullptr);
    return &top.value->back();
  }

  template <typename T>
  bool Put(T&& v) {
    *Slot() = json(std::forward<T>(v));
    return true;
  }

  bool Open(json container) {
    if (frames_.size() >= static_cast<std::size_t>(kMaxNestingDepth)) {
      error_ = Error{"too_large",
                     CurrentPath() + ": objects and arrays nest deeper than " +
                         std::to_string(kMaxNestingDepth) + " levels",
                     CurrentPath()};
      return false;
    }
    json* slot = Slot();
    *slot = std::move(container);
    frames_.push_back(Frame{slot, nullptr, {}});
    return true;
  }

  bool Close() {
    frames_.pop_back();
    return true;
  }

  // The pointer of the value being read: the pending key of each object, the next index of
  // the innermost array (its earlier elements are complete), the last index of outer arrays.
  std::string CurrentPath() const {
    std::string path;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const json& v = *frames_[i].value;
      if (v.is_object()) {
        path = Child(path, frames_[i].key);
      } else {
        const bool innermost = i + 1 == frames_.size();
        path = Child(path, innermost ? v.size() : v.size() - 1);
      }
    }
    return path;
  }

  bool Refuse(const char* code, const char* expected, const std::string& text) {
    const std::string path = CurrentPath();
    std::string shown = text.size() > 40 ? text.substr(0, 40) + "..." : text;
    error_ = Error{code,
                   (path.empty() ? std::string("the document") : path) + ": expected " + expected +
                       ", got " + shown + " (beyond the range of a double)",
                   path};
    return false;
  }

  json* root_;
  std::vector<Frame> frames_;
  std::optional<Error> error_;
};

}  // namespace

std::optional<Error> ParseJsonText(std::string_view text, json* out) {
  try {
    json document;
    DocumentBuilder builder(&document);
    const bool ok = json::sax_parse(text.begin(), text.end(), &builder);
    if (!ok || builder.error()) {
      if (builder.error()) return builder.error();
      return Error{"parse_error", "malformed JSON", ""};
    }
    *out = std::move(document);
    return std::nullopt;
  } catch (const std::bad_alloc&) {
    return Error{"too_large", "the document does not fit in memory", ""};
  } catch (const std::exception& e) {
    return Error{"parse_error", std::string("malformed JSON: ") + e.what(), ""};
  }
}

}  // namespace springtune::proto::detail
