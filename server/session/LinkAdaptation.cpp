#include "obscura/session/LinkAdaptation.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace obscura {

namespace {

// Each level about 0.7 times the bytes of the one above (JPEG bytes fall
// roughly with quality from 85 down, and with the pixel count).
constexpr std::array<LinkChoice, LinkAdaptation::LEVELS> LADDER{{
    {0, 1.0, 100, 1.0},
    {1, 1.0, 70, 0.7},
    {2, 1.0, 55, 0.5},
    {3, 0.85, 50, 0.35},
    {4, 0.7, 45, 0.25},
    {5, 0.6, 40, 0.18},
    {6, 0.5, 35, 0.12},
    {7, 0.4, 30, 0.08},
}};
constexpr double STEP_BYTES = 0.7;
constexpr double EWMA = 0.25;
constexpr int MIN_SAMPLES_DOWN = 2;  // fresh samples before stepping down
constexpr int MIN_SAMPLES_UP = 8;
constexpr double UP_HOLD_MS = 1000.0;

double millis(LinkEstimator::Clock::duration d) {
    return std::chrono::duration<double, std::milli>(d).count();
}

}  // namespace

LinkChoice LinkAdaptation::level(int index) {
    return LADDER[static_cast<std::size_t>(std::clamp(index, 0, LEVELS - 1))];
}

bool LinkAdaptation::update(const LinkEstimator::AckSample& sample,
                            const LinkEstimator::Estimates& link, Clock::time_point now) {
    if (!(mTargetMs > 0.0) || !sample.interactive) return false;
    if (mChanges > 0 && sample.sentAt < mChangedAt) return false;  // the old level's
    // The client's own time (decode, display) counts in the latency the user
    // sees, but fewer bytes do not shorten it: it joins the fixed part.
    const double ends = millis(sample.serverLatency) + millis(sample.clientHeld);
    const double latency = ends + std::max(0.0, millis(sample.ackDelay) - link.rttMinMs / 2.0);
    mLatencyMs = mFresh > 0 ? mLatencyMs + EWMA * (latency - mLatencyMs) : latency;
    mEndsMs = mFresh > 0 ? mEndsMs + EWMA * (ends - mEndsMs) : ends;
    ++mFresh;
    if (mFresh < MIN_SAMPLES_DOWN) return false;
    const double fixed = mEndsMs + link.rttMinMs / 2.0;  // what fewer bytes cannot shorten
    const double transit = mLatencyMs - fixed;
    if (mLatencyMs > mTargetMs && transit > 5.0 && transit > 0.25 * mLatencyMs) {
        // As many levels as bring the transit within 80 % of what is left.
        const double room = std::max(0.8 * (mTargetMs - fixed), 0.05 * transit);
        const int steps = std::clamp(
            static_cast<int>(std::ceil(std::log(room / transit) / std::log(STEP_BYTES))), 1, 3);
        if (mChoice.level + 1 >= LEVELS) return false;
        moveTo(std::min(LEVELS - 1, mChoice.level + steps), now);
        return true;
    }
    // Up one level once the latency has stayed well under the target, with
    // room for the level's larger frames.
    const bool roomAbove = fixed + transit / STEP_BYTES < 0.8 * mTargetMs;
    if (mChoice.level > 0 && mLatencyMs < 0.6 * mTargetMs && roomAbove &&
        mFresh >= MIN_SAMPLES_UP && millis(now - mChangedAt) >= UP_HOLD_MS) {
        moveTo(mChoice.level - 1, now);
        return true;
    }
    return false;
}

void LinkAdaptation::moveTo(int level, Clock::time_point now) {
    mChoice = LinkAdaptation::level(level);
    mChangedAt = now;
    mFresh = 0;
    ++mChanges;
}

}  // namespace obscura
