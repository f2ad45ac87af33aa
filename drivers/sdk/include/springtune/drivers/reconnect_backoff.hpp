// The delays between a driver's connection attempts (issue 5: "drivers reconnect with
// back-off"). Attempt k (0-based) after a failure waits min(max_s, initial_s · factor^k),
// shortened by a random fraction of at most `jitter`: a lab whose daemon restarts sees its
// drivers come back spread over an interval instead of all in the same millisecond, and the
// delay never exceeds the stated bound (the jitter only subtracts). A connection that got as
// far as the daemon's welcome resets the sequence, so a daemon restart costs initial_s, not the
// delay a long outage had grown to.
#pragma once

#include <cstdint>
#include <random>
#include <string>

namespace springtune::drivers {

struct BackoffOptions {
  double initial_s = 0.5;  // the first delay
  double factor = 2.0;     // each failed attempt multiplies the delay by this
  double max_s = 10.0;     // the delay grows no further
  double jitter = 0.2;     // each delay is shortened by a uniform fraction in [0, jitter)

  // Empty when valid, else what is wrong, naming the field ("backoff.factor: ...").
  std::string Validate() const;
};

class ReconnectBackoff {
 public:
  explicit ReconnectBackoff(BackoffOptions options, std::uint64_t seed = std::random_device{}());

  // The delay before the next attempt, s; advances the sequence.
  double Next();
  // The upper bound of the delay Next() would return (no jitter, no advance).
  double Ceiling() const;
  // Back to initial_s (after a welcome).
  void Reset() { attempt_ = 0; }
  int attempt() const { return attempt_; }

 private:
  BackoffOptions options_;
  int attempt_ = 0;
  std::mt19937_64 random_;
};

}  // namespace springtune::drivers
