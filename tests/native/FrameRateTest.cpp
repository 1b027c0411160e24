// FrameRate: the native stats' fps is the rate of frames received, true for
// slow streams (never 0 while frames arrive) and 0 once they stop.
#include <gtest/gtest.h>

#include "FrameRate.h"

namespace obscura::native {
namespace {

using Clock = FrameRate::Clock;
using std::chrono::milliseconds;

TEST(FrameRate, SixtyFramesASecondReadSixty) {
    FrameRate rate;
    const Clock::time_point t0{};
    for (int i = 0; i < 120; ++i) rate.frameReceived(t0 + milliseconds(i * 1000 / 60));
    EXPECT_NEAR(rate.fps(t0 + milliseconds(2000)), 60.0, 0.6);
}

TEST(FrameRate, FramesSlowerThanOneASecondAreNotZero) {
    FrameRate rate;
    const Clock::time_point t0{};
    for (int i = 0; i < 4; ++i) rate.frameReceived(t0 + milliseconds(i * 1500));
    // Between frames, as a display polls it.
    EXPECT_NEAR(rate.fps(t0 + milliseconds(4500 + 700)), 1.0 / 1.5, 1e-6);
}

TEST(FrameRate, ReadsZeroWhenFramesStopAndStartsAfresh) {
    FrameRate rate;
    const Clock::time_point t0{};
    EXPECT_EQ(rate.fps(t0), 0.0);
    for (int i = 0; i < 30; ++i) rate.frameReceived(t0 + milliseconds(i * 20));
    EXPECT_GT(rate.fps(t0 + milliseconds(600)), 40.0);
    EXPECT_EQ(rate.fps(t0 + milliseconds(3000)), 0.0);
    // After the pause only the new frames count: 10 fps, not diluted by it.
    for (int i = 0; i < 5; ++i) rate.frameReceived(t0 + milliseconds(10000 + i * 100));
    EXPECT_NEAR(rate.fps(t0 + milliseconds(10450)), 10.0, 1e-6);
}

}  // namespace
}  // namespace obscura::native
