#pragma once
// The rate of frames received, as the stats show it: (n - 1) intervals over
// the span of the frames of the last WINDOW (at least the last two, so a
// stream slower than one a second reads 0.4 fps, not 0; bursts such as an
// interactive frame and its final one count as they come). It reads 0 once
// no frame has come for IDLE_FACTOR mean intervals and at least IDLE.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <deque>

namespace obscura::native {

class FrameRate {
  public:
    using Clock = std::chrono::steady_clock;

    void frameReceived(Clock::time_point at) {
        mTimes.push_back(at);
        while (mTimes.size() > MAX_TIMES || (mTimes.size() > 2 && at - mTimes.front() > WINDOW))
            mTimes.pop_front();
    }

    double fps(Clock::time_point now) const {
        if (mTimes.size() < 2 || paused(now)) return 0.0;
        const std::chrono::duration<double> span = mTimes.back() - mTimes.front();
        return span.count() > 0.0 ? static_cast<double>(mTimes.size() - 1) / span.count() : 0.0;
    }

  private:
    static constexpr auto WINDOW = std::chrono::seconds(5);
    static constexpr auto IDLE = std::chrono::seconds(2);
    static constexpr int IDLE_FACTOR = 2;
    static constexpr std::size_t MAX_TIMES = 240;

    bool paused(Clock::time_point now) const {
        const auto mean = (mTimes.back() - mTimes.front()) / static_cast<int>(mTimes.size() - 1);
        const Clock::duration idle = std::max<Clock::duration>(IDLE, IDLE_FACTOR * mean);
        return now - mTimes.back() > idle;
    }

    std::deque<Clock::time_point> mTimes;
};

}  // namespace obscura::native
