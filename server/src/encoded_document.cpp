// Encoded response bodies (encoded_document.hpp).
#include "springtune/server/encoded_document.hpp"

#include <zlib.h>

#include <cctype>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string_view>

namespace springtune::server {
namespace {

// FNV-1a over 64 bits: the same bytes give the same ETag in every daemon sharing a store
// (std::hash promises that only within one program).
std::uint64_t Fnv1a(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ULL;
  }
  return h;
}

std::string Gzip(const std::string& in) {
  z_stream z{};
  // windowBits 15 + 16: a gzip wrapper, not zlib's own.
  if (deflateInit2(&z, Z_DEFAULT_COMPRESSION, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) {
    throw std::runtime_error("gzip: zlib could not start");
  }
  std::string out(deflateBound(&z, static_cast<uLong>(in.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END) throw std::runtime_error("gzip: zlib could not compress");
  return out;
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

bool IEquals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i]))) {
      return false;
    }
  }
  return true;
}

// Calls `each` with every comma-separated, trimmed item of a header list.
template <typename F>
void ForEachItem(std::string_view list, F&& each) {
  while (!list.empty()) {
    const std::size_t comma = list.find(',');
    each(Trim(list.substr(0, comma)));
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
}

}  // namespace

std::size_t EncodedDocument::bytes() const {
  return (body ? body->size() : 0) + (gzip ? gzip->size() : 0) + etag.size() + gzip_etag.size();
}

bool EncodedDocument::compressible() const { return body && body->size() >= kMinGzipBytes; }

EncodedDocument EncodeDocument(std::string body) {
  EncodedDocument doc;
  char tag[48];
  std::snprintf(tag, sizeof tag, "\"%016llx-%zx\"", static_cast<unsigned long long>(Fnv1a(body)),
                body.size());
  doc.etag = tag;
  doc.body = std::make_shared<const std::string>(std::move(body));
  return doc;
}

EncodedDocument WithGzip(const EncodedDocument& doc) {
  EncodedDocument out = doc;
  if (!doc.compressible() || doc.gzip) return out;
  out.gzip = std::make_shared<const std::string>(Gzip(*doc.body));
  out.gzip_etag = doc.etag.substr(0, doc.etag.size() - 1) + "-gz\"";
  return out;
}

bool AcceptsGzip(const std::string& accept_encoding) {
  int gzip = -1, star = -1;  // -1: not listed; 0: refused (q=0); 1: accepted
  ForEachItem(accept_encoding, [&](std::string_view item) {
    const std::size_t semi = item.find(';');
    const std::string_view coding = Trim(item.substr(0, semi));
    double q = 1;
    if (semi != std::string_view::npos) {
      const std::string param(Trim(item.substr(semi + 1)));
      if (param.size() > 2 && (param[0] == 'q' || param[0] == 'Q') && param[1] == '=') {
        q = std::strtod(param.c_str() + 2, nullptr);
      }
    }
    if (IEquals(coding, "gzip") || IEquals(coding, "x-gzip")) gzip = q > 0 ? 1 : 0;
    if (coding == "*") star = q > 0 ? 1 : 0;
  });
  return gzip == 1 || (gzip == -1 && star == 1);
}

bool NoneMatchHits(const std::string& if_none_match, const std::string& etag) {
  bool hit = false;
  ForEachItem(if_none_match, [&](std::string_view item) {
    if (item == "*") hit = true;
    if (item.rfind("W/", 0) == 0) item.remove_prefix(2);
    if (item == etag) hit = true;
  });
  return hit;
}

}  // namespace springtune::server
