#pragma once
// The bit rate of the frames received, as the stats show it: payload bits of
// the frames of the last WINDOW over the time since the oldest of them (at
// least the last two frames), so a burst reads what the link carried.
#include <chrono>
#include <cstddef>
#include <deque>
#include <utility>

namespace obscura::native {

class BitRate {
  public:
    using Clock = std::chrono::steady_clock;

    void frameReceived(Clock::time_point at, std::size_t bytes) {
        mFrames.emplace_back(at, bytes);
        mBytes += bytes;
        while (mFrames.size() > MAX_FRAMES ||
               (mFrames.size() > 2 && at - mFrames.front().first > WINDOW)) {
            mBytes -= mFrames.front().second;
            mFrames.pop_front();
        }
    }

    // Bits per second; 0 before two frames, or once none came for a WINDOW.
    double bitsPerSecond(Clock::time_point now) const {
        if (mFrames.size() < 2 || now - mFrames.back().first > WINDOW) return 0.0;
        const std::chrono::duration<double> span = now - mFrames.front().first;
        return span.count() > 0.0 ? 8.0 * static_cast<double>(mBytes) / span.count() : 0.0;
    }

  private:
    static constexpr auto WINDOW = std::chrono::seconds(2);
    static constexpr std::size_t MAX_FRAMES = 480;

    std::deque<std::pair<Clock::time_point, std::size_t>> mFrames;
    std::size_t mBytes = 0;
};

}  // namespace obscura::native
