#pragma once
// One session's recent frame timings, for get_stats and /metrics: the last
// RecentSamples::CAPACITY values of each, so percentiles follow what the
// user sees now, in bounded memory.
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>

#include "obscura/protocol/ServerMessages.h"

namespace obscura {

class RecentSamples {
  public:
    static constexpr std::size_t CAPACITY = 128;
    void add(std::uint32_t value);
    // Nearest-rank percentile of the samples kept, q in [0, 1]; 0 when empty.
    std::uint32_t percentile(double q) const;
    std::size_t size() const { return mCount; }

  private:
    std::array<std::uint32_t, CAPACITY> mValues{};
    std::size_t mCount = 0;
    std::size_t mNext = 0;
};

struct SessionTimings {
    RecentSamples queueWaitUs;  // state arrival to render start (interactive frames)
    RecentSamples renderUs;     // every frame
    RecentSamples encodeUs;     // every frame
    RecentSamples latencyUs;    // state arrival to the frame handed over (interactive)
    RecentSamples sliceUs;      // each turn on the render thread: a frame, or a slice of one
    std::uint64_t framesRendered = 0;

    protocol::SessionStats summary(std::uint64_t framesDropped, double renderSeconds) const;
};

// Microseconds between two steady_clock points, clamped to the wire's u32.
template <typename Duration>
std::uint32_t clampedMicros(Duration d) {
    const auto us = std::chrono::duration_cast<std::chrono::microseconds>(d).count();
    if (us < 0) return 0;
    return us > 0xFFFFFFFFll ? 0xFFFFFFFFu : static_cast<std::uint32_t>(us);
}

}  // namespace obscura
