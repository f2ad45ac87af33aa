// The dashboard's files (server/dashboard/README.md), read into memory once when the daemon
// starts, so that serving them is a map lookup on the I/O thread and the router stays free of
// file I/O. Each file gets its content type from its extension and a strong ETag (a hash of
// its bytes), so a browser revalidates with If-None-Match and gets 304.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>

namespace springtune::server {

struct StaticAsset {
  std::string body;
  std::string content_type;
  std::string etag;  // quoted, as sent
};

class StaticAssets {
 public:
  // Every regular file under `dir` (symbolic links are not followed out of it), keyed by its
  // path from `dir` with a leading '/' ("/index.html", "/assets/app.js"). Nothing, with the
  // reason in `error`, when `dir` is not a readable folder, holds no index.html, or holds more
  // than `max_bytes`.
  static std::optional<StaticAssets> Load(const std::string& dir, std::string* error,
                                          std::size_t max_bytes = 64u << 20);

  const StaticAsset* Find(const std::string& path) const;
  std::size_t files() const { return files_.size(); }
  std::size_t bytes() const { return bytes_; }
  const std::string& root() const { return root_; }

 private:
  std::map<std::string, StaticAsset> files_;
  std::size_t bytes_ = 0;
  std::string root_;
};

// The content type of a file name by its extension (application/octet-stream when unknown).
std::string ContentTypeOf(const std::string& name);

}  // namespace springtune::server
