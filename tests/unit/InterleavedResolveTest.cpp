// The resolve of interactive frames' interleaved jitter (RenderSettings::
// interleavedJitter): every 2x2 phase gets a quarter of the weight, edges
// included, so the pattern vanishes and nothing else moves.
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "obscura/render/InterleavedResolve.h"

namespace obscura {
namespace {

std::vector<std::uint8_t> image(int width, int height, auto&& value) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int c = 0; c < 4; ++c)
                rgba[(static_cast<std::size_t>(y) * width + x) * 4 + c] =
                    static_cast<std::uint8_t>(value(x, y, c));
    return rgba;
}

// The four phases of raycast.frag's rayStartOffset, as values 40 apart:
// their mean is the same whichever block a pixel's 3x3 window covers.
int phaseValue(int x, int y, int c) {
    const int phase = ((x & 1) << 1) | ((x ^ y) & 1);
    return 20 + 40 * phase + c;
}

TEST(InterleavedResolve, TheTwoByTwoPatternBecomesItsMeanEverywhereEdgesIncluded) {
    for (const auto& [w, h] :
         {std::pair{7, 5}, std::pair{8, 6}, std::pair{2, 2}, std::pair{3, 9}}) {
        auto rgba = image(w, h, phaseValue);
        resolveInterleavedJitter(rgba, w, h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                for (int c = 0; c < 4; ++c)
                    ASSERT_EQ(rgba[(static_cast<std::size_t>(y) * w + x) * 4 + c], 80 + c)
                        << w << "x" << h << " at " << x << "," << y << " channel " << c;
    }
}

TEST(InterleavedResolve, ASmoothImageStaysAsItWas) {
    // A linear ramp: the tent is symmetric, so it keeps it (edges mirror it,
    // which bends it there; the inside is exact).
    const auto ramp = [](int x, int y, int c) { return 10 + 3 * x + 5 * y + c; };
    auto rgba = image(16, 12, ramp);
    const auto before = rgba;
    resolveInterleavedJitter(rgba, 16, 12);
    for (int y = 1; y < 11; ++y)
        for (int x = 1; x < 15; ++x)
            for (int c = 0; c < 4; ++c) {
                const std::size_t i = (static_cast<std::size_t>(y) * 16 + x) * 4 + c;
                ASSERT_EQ(rgba[i], before[i]) << x << "," << y;
            }
}

TEST(InterleavedResolve, APointSpreadsAsTheTent) {
    auto rgba = image(5, 5, [](int x, int y, int) { return x == 2 && y == 2 ? 160 : 0; });
    resolveInterleavedJitter(rgba, 5, 5);
    const auto at = [&](int x, int y) { return rgba[(static_cast<std::size_t>(y) * 5 + x) * 4]; };
    EXPECT_EQ(at(2, 2), 40);  // 4/16 of 160
    EXPECT_EQ(at(1, 2), 20);
    EXPECT_EQ(at(2, 3), 20);
    EXPECT_EQ(at(1, 1), 10);
    EXPECT_EQ(at(0, 0), 0);
    EXPECT_EQ(at(4, 2), 0);
}

TEST(InterleavedResolve, DegenerateSizesAndShortBuffersAreSafe) {
    auto one = image(1, 1, [](int, int, int c) { return 7 + c; });
    resolveInterleavedJitter(one, 1, 1);
    EXPECT_EQ(one[0], 7);
    EXPECT_EQ(one[3], 10);
    auto line = image(6, 1, phaseValue);
    resolveInterleavedJitter(line, 6, 1);  // one row: the vertical taps are itself
    for (int x = 0; x < 6; ++x) EXPECT_EQ(line[static_cast<std::size_t>(x) * 4], 80) << x;
    std::vector<std::uint8_t> shortBuffer(10, 1);
    resolveInterleavedJitter(shortBuffer, 4, 4);  // too small: left alone
    EXPECT_EQ(shortBuffer, std::vector<std::uint8_t>(10, 1));
    resolveInterleavedJitter(shortBuffer, 0, -3);
}

}  // namespace
}  // namespace obscura
