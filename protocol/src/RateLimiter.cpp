#include "obscura/protocol/RateLimiter.h"

#include <algorithm>

namespace obscura::protocol {

RateLimiter::RateLimiter(const Limits& limits)
    : RateLimiter(static_cast<double>(limits.maxInputRate),
                  static_cast<double>(limits.maxInputBurst)) {}

RateLimiter::RateLimiter(double ratePerSecond, double burst)
    : mRate(ratePerSecond), mBurst(std::max(burst, 1.0)), mTokens(mBurst) {}

Expected<void> RateLimiter::accept(std::uint64_t nowUs) {
    if (mStarted && nowUs > mLastUs)
        mTokens = std::min(mBurst, mTokens + static_cast<double>(nowUs - mLastUs) * mRate / 1e6);
    // Time going backwards (clock change) refills nothing rather than failing.
    if (!mStarted || nowUs > mLastUs) mLastUs = nowUs;
    mStarted = true;
    // The epsilon absorbs rounding of the refill, so exactly-on-time inputs pass.
    if (mTokens < 1.0 - 1e-9)
        return DecodeError{ErrorCode::RateLimited, "", "more than the allowed inputs per second",
                           std::nullopt};
    mTokens = std::max(0.0, mTokens - 1.0);
    return {};
}

}  // namespace obscura::protocol
