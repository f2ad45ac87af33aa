// The finished jobs' documents, encoded (issue 17). A finished job's document changes only when
// an execution of it is created or changes state, so the router keeps it encoded (identity,
// gzip, ETag: encoded_document.hpp) and serves polls from here without a query, a JSON print or
// a copy. Bounded in bytes (`springtuned --cache-mb`), least recently used out first. The
// driver hub invalidates a job on every change of its executions; with a store shared by
// several daemons (PostgreSQL) an entry also expires after `max_age`, since another daemon's
// dispatches are not heard here.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>

#include "springtune/server/encoded_document.hpp"

namespace springtune::server {

class JobDocumentCache {
 public:
  // max_age 0: entries live until evicted or invalidated.
  explicit JobDocumentCache(std::size_t max_bytes,
                            std::chrono::milliseconds max_age = std::chrono::milliseconds(0));
  JobDocumentCache(const JobDocumentCache&) = delete;
  JobDocumentCache& operator=(const JobDocumentCache&) = delete;

  std::shared_ptr<const EncodedDocument> Find(const std::string& id);
  // The invalidation count, read before the store is: Put refuses a document read before an
  // invalidation that came after (it may be stale).
  std::uint64_t epoch() const;
  // A document replacing one with the same ETag (its gzip form added) keeps the age of the old.
  void Put(const std::string& id, std::shared_ptr<const EncodedDocument> doc, std::uint64_t epoch);
  void Invalidate(const std::string& id);

  std::size_t bytes() const;
  std::size_t entries() const;
  std::uint64_t hits() const;
  std::uint64_t misses() const;

 private:
  struct Entry {
    std::string id;
    std::shared_ptr<const EncodedDocument> doc;
    std::chrono::steady_clock::time_point stored;
  };
  void EraseLocked(std::list<Entry>::iterator it);

  const std::size_t max_bytes_;
  const std::chrono::milliseconds max_age_;
  mutable std::mutex mutex_;  // held for a lookup and a list splice, never for I/O
  std::list<Entry> lru_;      // most recent first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::size_t bytes_ = 0;
  std::uint64_t epoch_ = 0;
  std::uint64_t hits_ = 0;
  std::uint64_t misses_ = 0;
};

}  // namespace springtune::server
