// The mean a refined still sends (StillAccumulation.h): exact rounded means,
// a fresh start on pass 0, a new size or a skipped pass, and no reads past a
// short frame.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "obscura/session/StillAccumulation.h"

namespace obscura {
namespace {

std::vector<std::uint8_t> filled(int pixels, std::uint8_t value) {
    return std::vector<std::uint8_t>(static_cast<std::size_t>(pixels) * 4, value);
}

TEST(StillAccumulation, EachFrameBecomesTheRoundedMeanOfThePassesSoFar) {
    StillAccumulation still;
    const std::uint8_t values[] = {10, 20, 255, 0};
    const std::uint8_t means[] = {10, 15, 95, 71};  // 10, 15, 95, 71.25 rounded
    for (int pass = 0; pass < 4; ++pass) {
        auto frame = filled(6, values[pass]);
        EXPECT_EQ(still.add(frame, 3, 2, pass), pass + 1);
        for (std::uint8_t v : frame) ASSERT_EQ(v, means[pass]) << "pass " << pass;
    }
}

TEST(StillAccumulation, SixteenFullPassesStayExact) {
    StillAccumulation still;
    for (int pass = 0; pass < 16; ++pass) {
        auto frame = filled(1, 255);
        still.add(frame, 1, 1, pass);
        EXPECT_EQ(frame[0], 255);  // 16 x 255 in 16 bits: no wrap
    }
}

TEST(StillAccumulation, PassZeroANewSizeOrASkippedPassStartsOver) {
    StillAccumulation still;
    auto a = filled(4, 100);
    still.add(a, 2, 2, 0);
    auto b = filled(4, 200);
    EXPECT_EQ(still.add(b, 2, 2, 0), 1);  // a new still
    EXPECT_EQ(b[0], 200);
    auto c = filled(2, 0);
    EXPECT_EQ(still.add(c, 2, 1, 1), 1);  // another size
    EXPECT_EQ(c[0], 0);
    auto d = filled(2, 50);
    EXPECT_EQ(still.add(d, 2, 1, 3), 1);  // pass 1 and 2 missing
    EXPECT_EQ(d[0], 50);
    auto e = filled(2, 150);
    EXPECT_EQ(still.add(e, 2, 1, 1), 2);
    EXPECT_EQ(e[0], 100);
}

TEST(StillAccumulation, AShortOrEmptyFrameIsLeftAlone) {
    StillAccumulation still;
    auto a = filled(4, 100);
    still.add(a, 2, 2, 0);
    std::vector<std::uint8_t> shortFrame(7, 9);  // 2x2 needs 16 bytes
    EXPECT_EQ(still.add(shortFrame, 2, 2, 1), 1);
    EXPECT_EQ(shortFrame, std::vector<std::uint8_t>(7, 9));
    EXPECT_EQ(still.memoryBytes(), 0u);  // and the sums are gone
    std::vector<std::uint8_t> none;
    EXPECT_EQ(still.add(none, 0, 0, 0), 1);
    EXPECT_EQ(still.add(none, -3, 5, 0), 1);
}

TEST(StillAccumulation, ReleaseFreesTheSums) {
    StillAccumulation still;
    auto a = filled(1000, 1);
    still.add(a, 100, 10, 0);
    EXPECT_GE(still.memoryBytes(), 4000u * sizeof(std::uint16_t));
    still.release();
    EXPECT_EQ(still.memoryBytes(), 0u);
    EXPECT_EQ(still.passes(), 0);
}

}  // namespace
}  // namespace obscura
