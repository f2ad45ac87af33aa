// The byte-bounded cache of finished jobs' documents (job_document_cache.hpp).
#include "springtune/server/job_document_cache.hpp"

namespace springtune::server {

JobDocumentCache::JobDocumentCache(std::size_t max_bytes, std::chrono::milliseconds max_age)
    : max_bytes_(max_bytes), max_age_(max_age) {}

std::shared_ptr<const EncodedDocument> JobDocumentCache::Find(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(id);
  if (it == index_.end()) {
    ++misses_;
    return nullptr;
  }
  if (max_age_.count() > 0 && std::chrono::steady_clock::now() - it->second->stored > max_age_) {
    EraseLocked(it->second);
    ++misses_;
    return nullptr;
  }
  lru_.splice(lru_.begin(), lru_, it->second);
  ++hits_;
  return it->second->doc;
}

std::uint64_t JobDocumentCache::epoch() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return epoch_;
}

void JobDocumentCache::Put(const std::string& id, std::shared_ptr<const EncodedDocument> doc,
                           std::uint64_t epoch) {
  const std::size_t size = doc->bytes() + id.size();
  std::lock_guard<std::mutex> lock(mutex_);
  if (epoch != epoch_ || size > max_bytes_) return;
  // The same document again (its gzip form added): it keeps the age of what was read.
  auto stored = std::chrono::steady_clock::now();
  if (const auto it = index_.find(id); it != index_.end()) {
    if (it->second->doc->etag == doc->etag) stored = it->second->stored;
    EraseLocked(it->second);
  }
  while (bytes_ + size > max_bytes_ && !lru_.empty()) EraseLocked(std::prev(lru_.end()));
  lru_.push_front(Entry{id, std::move(doc), stored});
  index_[id] = lru_.begin();
  bytes_ += size;
}

void JobDocumentCache::Invalidate(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++epoch_;
  if (const auto it = index_.find(id); it != index_.end()) EraseLocked(it->second);
}

void JobDocumentCache::EraseLocked(std::list<Entry>::iterator it) {
  bytes_ -= it->doc->bytes() + it->id.size();
  index_.erase(it->id);
  lru_.erase(it);
}

std::size_t JobDocumentCache::bytes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return bytes_;
}

std::size_t JobDocumentCache::entries() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return index_.size();
}

std::uint64_t JobDocumentCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

std::uint64_t JobDocumentCache::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

}  // namespace springtune::server
