// The dashboard's files in memory (static_assets.hpp).
#include "springtune/server/static_assets.hpp"

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <system_error>

namespace springtune::server {
namespace {

namespace fs = std::filesystem;

// FNV-1a, 64 bits: an ETag only has to change when the bytes do.
std::string EtagOf(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char text[24];
  std::snprintf(text, sizeof text, "\"%016llx\"", static_cast<unsigned long long>(h));
  return text;
}

}  // namespace

std::string ContentTypeOf(const std::string& name) {
  static const std::map<std::string, std::string> kTypes = {
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".mjs", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
      {".map", "application/json"},
  };
  const std::string ext = fs::path(name).extension().string();
  const auto it = kTypes.find(ext);
  return it == kTypes.end() ? "application/octet-stream" : it->second;
}

std::optional<StaticAssets> StaticAssets::Load(const std::string& dir, std::string* error,
                                               std::size_t max_bytes) {
  std::error_code ec;
  const fs::path root = fs::canonical(dir, ec);
  if (ec || !fs::is_directory(root, ec)) {
    *error = dir + ": not a folder";
    return std::nullopt;
  }
  StaticAssets assets;
  assets.root_ = root.string();
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    std::ifstream in(it->path(), std::ios::binary);
    std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!in.good() && !in.eof()) {
      *error = it->path().string() + ": cannot be read";
      return std::nullopt;
    }
    assets.bytes_ += body.size();
    if (assets.bytes_ > max_bytes) {
      *error = dir + ": holds more than " + std::to_string(max_bytes) + " bytes";
      return std::nullopt;
    }
    const std::string key = "/" + fs::relative(it->path(), root).generic_string();
    StaticAsset asset{std::move(body), ContentTypeOf(key), ""};
    asset.etag = EtagOf(asset.body);
    assets.files_.emplace(key, std::move(asset));
  }
  if (ec) {
    *error = dir + ": " + ec.message();
    return std::nullopt;
  }
  if (assets.Find("/index.html") == nullptr) {
    *error = dir + ": holds no index.html";
    return std::nullopt;
  }
  return assets;
}

const StaticAsset* StaticAssets::Find(const std::string& path) const {
  const auto it = files_.find(path);
  return it == files_.end() ? nullptr : &it->second;
}

}  // namespace springtune::server
