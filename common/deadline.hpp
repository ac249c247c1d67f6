// A point in time after which an iterative solve (GMRES, relaxation, rotation Newton) gives up
// and reports that it ran out of time, so one request cannot keep a server busy for ever. The
// kernels only ask `expired()` once per iteration; who sets the deadline (a server, per
// request) and how the outcome is reported over the wire is the caller's business.
// Convention: a default-constructed Deadline never expires.
#pragma once

#include <chrono>
#include <cmath>

namespace capsim::common {

class Deadline {
 public:
  using Clock = std::chrono::steady_clock;
  Deadline() = default;
  /// Expires `seconds` from now; +inf (or anything past ~292 years) never expires.
  static Deadline in_seconds(double seconds) {
    Deadline d;
    if (std::isfinite(seconds) && seconds < 9e9)
      d.at_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
    return d;
  }
  bool expired() const { return at_ != Clock::time_point::max() && Clock::now() >= at_; }

 private:
  Clock::time_point at_ = Clock::time_point::max();
};

}  // namespace capsim::common
