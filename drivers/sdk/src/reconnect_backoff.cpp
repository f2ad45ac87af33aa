// The back-off sequence (reconnect_backoff.hpp).
#include "springtune/drivers/reconnect_backoff.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace springtune::drivers {

std::string BackoffOptions::Validate() const {
  std::ostringstream out;
  if (!std::isfinite(initial_s) || initial_s <= 0.0) {
    out << "backoff.initial_s: expected a delay > 0 s, got " << initial_s;
  } else if (!std::isfinite(factor) || factor < 1.0) {
    out << "backoff.factor: expected a factor >= 1, got " << factor;
  } else if (!std::isfinite(max_s) || max_s < initial_s) {
    out << "backoff.max_s: expected a delay >= initial_s (" << initial_s << " s), got " << max_s;
  } else if (!std::isfinite(jitter) || jitter < 0.0 || jitter >= 1.0) {
    out << "backoff.jitter: expected a fraction in [0, 1), got " << jitter;
  }
  return out.str();
}

ReconnectBackoff::ReconnectBackoff(BackoffOptions options, std::uint64_t seed)
    : options_(options), random_(seed) {}

double ReconnectBackoff::Ceiling() const {
  // Multiplying step by step (not pow) stops at the cap before a long outage overflows.
  double delay = options_.initial_s;
  for (int k = 0; k < attempt_ && delay < options_.max_s; ++k) delay *= options_.factor;
  return std::min(delay, options_.max_s);
}

double ReconnectBackoff::Next() {
  const double ceiling = Ceiling();
  ++attempt_;
  std::uniform_real_distribution<double> fraction(0.0, 1.0);
  return ceiling * (1.0 - options_.jitter * fraction(random_));
}

}  // namespace springtune::drivers
