// A response body as it goes on the wire, made once (issue 17): the identity bytes, their
// strong ETag, and, for bodies worth compressing, their gzip form with its own ETag (a
// different representation, so a different strong validator, RFC 9110 §8.8.3). A finished
// job's document is immutable, so the daemon encodes it once and serves the same buffers to
// every poll; the gzip is zlib's (Debian zlib1g-dev), not a hand-written deflate.
// The gzip form is made when a client first asks for it, not with the document: deflating a
// result of ~80 KB took ~3 ms, a third of the daemon's CPU per job, for clients (the lab's
// scripts, the CLI) that never ask for gzip.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

namespace springtune::server {

struct EncodedDocument {
  std::shared_ptr<const std::string> body;  // identity
  std::string etag;                         // quoted, e.g. "\"5f0c...-14c2a\""
  std::shared_ptr<const std::string> gzip;  // null until made (WithGzip), or when too small
  std::string gzip_etag;
  // The bytes held: what a byte-bounded cache charges for the entry.
  std::size_t bytes() const;
  // Long enough to gain from gzip (so the representation varies with Accept-Encoding).
  bool compressible() const;
};

// Bodies shorter than this go out as they are: gzip's header would eat the gain.
constexpr std::size_t kMinGzipBytes = 1024;

// Encodes `body`: its ETag; no gzip yet.
EncodedDocument EncodeDocument(std::string body);

// `doc` with its gzip form added (`doc` itself when it is not compressible or has it already).
EncodedDocument WithGzip(const EncodedDocument& doc);

// RFC 9110 §12.5.3, reduced to what matters here: does the client take gzip? ("gzip" or "*"
// listed with a q-value other than 0.)
bool AcceptsGzip(const std::string& accept_encoding);

// RFC 9110 §13.1.2: does an If-None-Match list (or "*") match `etag`? Weak comparison, as the
// RFC asks for If-None-Match: W/"x" matches "x".
bool NoneMatchHits(const std::string& if_none_match, const std::string& etag);

}  // namespace springtune::server
