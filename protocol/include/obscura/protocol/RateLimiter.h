#pragma once
// Token bucket for limits.maxInputRate / maxInputBurst. Time is passed in
// (microseconds from any monotonic origin) so it is deterministic to test and
// the protocol library needs no clock.
#include <cstdint>

#include "obscura/protocol/Expected.h"
#include "obscura/protocol/Limits.h"

namespace obscura::protocol {

class RateLimiter {
  public:
    explicit RateLimiter(const Limits& limits = {});
    RateLimiter(double ratePerSecond, double burst);

    // One input at nowUs: ok, or rate_limited when the bucket is empty.
    Expected<void> accept(std::uint64_t nowUs);

  private:
    double mRate;
    double mBurst;
    double mTokens;
    std::uint64_t mLastUs = 0;
    bool mStarted = false;
};

}  // namespace obscura::protocol
