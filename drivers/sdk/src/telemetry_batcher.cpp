// Batching telemetry samples (telemetry_batcher.hpp).
#include "springtune/drivers/telemetry_batcher.hpp"

#include <algorithm>
#include <utility>

namespace springtune::drivers {

TelemetryBatcher::TelemetryBatcher(TelemetrySink& sink, int joints, std::size_t batch_samples)
    : sink_(sink),
      joints_(static_cast<std::size_t>(std::max(joints, 0))),
      batch_samples_(std::max<std::size_t>(batch_samples, 1)) {
  Clear();
}

void TelemetryBatcher::Clear() {
  batch_ = proto::driver::Telemetry{};
  batch_.q.assign(joints_, {});
  batch_.theta.assign(joints_, {});
  batch_.current.assign(joints_, {});
}

bool TelemetryBatcher::Add(double t, const std::vector<double>& q, const std::vector<double>& theta,
                           const std::vector<double>& current) {
  if (q.size() != joints_ || theta.size() != joints_ || current.size() != joints_) return false;
  batch_.t.push_back(t);
  for (std::size_t j = 0; j < joints_; ++j) {
    batch_.q[j].push_back(q[j]);
    batch_.theta[j].push_back(theta[j]);
    batch_.current[j].push_back(current[j]);
  }
  return batch_.t.size() < batch_samples_ || Flush();
}

bool TelemetryBatcher::Flush() {
  if (batch_.t.empty()) return true;
  proto::driver::Telemetry full = std::move(batch_);
  Clear();
  return sink_.Push(std::move(full));
}

}  // namespace springtune::drivers
