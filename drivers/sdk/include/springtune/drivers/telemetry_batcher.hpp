// Samples in, telemetry batches out: what an arm's control loop calls once per sensor read so
// that it does not build the protocol's [joint][sample] arrays itself. A batch goes to the
// sink when it holds `batch_samples` samples (a WebSocket frame per sample would cost more
// than the sample), and Flush() sends the remainder at the end of the run.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "springtune/drivers/arm.hpp"

namespace springtune::drivers {

class TelemetryBatcher {
 public:
  TelemetryBatcher(TelemetrySink& sink, int joints, std::size_t batch_samples = 100);

  // One sample: t in s since the start of the run, q and θ in rad, the motor current in A, one
  // entry per joint each. False when the sizes are wrong (nothing is added) or when a full
  // batch could not be sent (TelemetrySink::Push).
  bool Add(double t, const std::vector<double>& q, const std::vector<double>& theta,
           const std::vector<double>& current);
  // Sends what is buffered (nothing to do: true).
  bool Flush();

  std::size_t buffered() const { return batch_.t.size(); }

 private:
  void Clear();

  TelemetrySink& sink_;
  std::size_t joints_;
  std::size_t batch_samples_;
  proto::driver::Telemetry batch_;
};

}  // namespace springtune::drivers
