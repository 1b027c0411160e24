// BitRate: the native stats' Mbit/s is what the frames received carried over
// the last two seconds, and 0 once they stop.
#include <gtest/gtest.h>

#include "BitRate.h"

namespace obscura::native {
namespace {

using Clock = BitRate::Clock;
using std::chrono::milliseconds;

TEST(BitRate, ThirtyFramesOfTenKilobytesASecondRead2400Kbits) {
    BitRate rate;
    const Clock::time_point t0{};
    for (int i = 0; i <= 90; ++i) rate.frameReceived(t0 + milliseconds(i * 100 / 3), 10'000);
    // 61 frames in the 2 s window: 61 * 80 000 bits over 2 s.
    EXPECT_NEAR(rate.bitsPerSecond(t0 + milliseconds(3000)), 2.44e6, 0.05e6);
}

TEST(BitRate, ReadsZeroBeforeTwoFramesAndAfterTheyStop) {
    BitRate rate;
    const Clock::time_point t0{};
    EXPECT_EQ(rate.bitsPerSecond(t0), 0.0);
    rate.frameReceived(t0, 1000);
    EXPECT_EQ(rate.bitsPerSecond(t0 + milliseconds(10)), 0.0);
    rate.frameReceived(t0 + milliseconds(100), 1000);
    EXPECT_GT(rate.bitsPerSecond(t0 + milliseconds(100)), 0.0);
    EXPECT_EQ(rate.bitsPerSecond(t0 + milliseconds(2200)), 0.0);
}

}  // namespace
}  // namespace obscura::native
