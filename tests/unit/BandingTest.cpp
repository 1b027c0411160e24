// The banding score on synthetic images: a terraced ramp is banding, a
// smooth ramp with a constant offset is not, although RMSE ranks them the
// other way round; white noise scores about 1 against its own sigma.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "obscura/eval/Banding.h"
#include "obscura/eval/ImageMetrics.h"

namespace obscura {
namespace {

constexpr int W = 128, H = 64;

std::vector<float> ramp(float offset) {
    std::vector<float> y(static_cast<std::size_t>(W * H));
    for (int r = 0; r < H; ++r)
        for (int x = 0; x < W; ++x)
            y[static_cast<std::size_t>(r * W + x)] = 0.2f + 0.5f * x / (W - 1) + offset;
    return y;
}

// The ramp quantised into terraces `period` px wide (a staircase around the
// ramp: zero mean error, error amplitude step / 2).
std::vector<float> terraced(int period) {
    std::vector<float> y = ramp(0.0f);
    for (int r = 0; r < H; ++r)
        for (int x = 0; x < W; ++x)
            y[static_cast<std::size_t>(r * W + x)] =
                0.2f + 0.5f * static_cast<float>((x / period) * period + period / 2) / (W - 1);
    return y;
}

RgbImage grey(const std::vector<float>& luma) {
    RgbImage image{W, H, {}};
    for (float v : luma) image.rgb.insert(image.rgb.end(), {v, v, v});
    return image;
}

TEST(Banding, TerracesScoreHighWhereRmseRanksThemBetterThanAnOffset) {
    const std::vector<float> reference = ramp(0.0f);
    const std::vector<float> bands = terraced(8);  // step 0.0315: error within +-0.016
    const std::vector<float> offset = ramp(0.03f);
    const std::vector<std::uint8_t> all(static_cast<std::size_t>(W * H), 1);
    const std::vector<float> noise(static_cast<std::size_t>(W * H), 0.002f);

    const double rmseBands = compareImages(grey(bands), grey(reference)).rmse;
    const double rmseOffset = compareImages(grey(offset), grey(reference)).rmse;
    EXPECT_LT(rmseBands, rmseOffset);  // RMSE prefers the terraces

    const BandingScore b = bandingScore(bands, reference, noise, all, W, H);
    const BandingScore o = bandingScore(offset, reference, noise, all, W, H);
    EXPECT_GT(b.ratio, 3.0);   // well above the noise
    EXPECT_LT(o.ratio, 0.05);  // a constant offset has no band-pass energy
    EXPECT_GT(b.ratio, 50.0 * o.ratio);
}

TEST(Banding, WhiteNoiseScoresAboutOneAgainstItsOwnSigma) {
    std::mt19937 rng(7);
    std::normal_distribution<float> gauss(0.0f, 0.01f);
    const std::vector<float> reference = ramp(0.0f);
    std::vector<float> noisy = reference;
    for (float& v : noisy) v += gauss(rng);
    const std::vector<std::uint8_t> all(static_cast<std::size_t>(W * H), 1);
    const std::vector<float> sigma(static_cast<std::size_t>(W * H), 0.01f);
    const BandingScore s = bandingScore(noisy, reference, sigma, all, W, H);
    EXPECT_NEAR(s.ratio, 1.0, 0.1);
}

TEST(Banding, OnlyCoveredPixelsCount) {
    const std::vector<float> reference = ramp(0.0f);
    const std::vector<float> bands = terraced(8);
    const std::vector<float> noise(static_cast<std::size_t>(W * H), 0.002f);
    const std::vector<std::uint8_t> none(static_cast<std::size_t>(W * H), 0);
    const BandingScore s = bandingScore(bands, reference, noise, none, W, H);
    EXPECT_EQ(s.bandRms, 0.0);
    EXPECT_EQ(s.ratio, 0.0);
}

TEST(Banding, CoverageAndReferenceNoiseFromAFrame) {
    // 2x1 frame: background black, one covered mid-grey pixel.
    const std::uint8_t rgba[8] = {0, 0, 0, 255, 128, 128, 128, 255};
    const ImageView frame{2, 1, rgba};
    const auto covered = coveredPixels(frame, glm::vec3(0.0f));
    EXPECT_EQ(covered[0], 0);
    EXPECT_EQ(covered[1], 1);
    // A deterministic reference: quantisation only, and no standard error.
    const ReferenceNoise q = referenceNoise(frame, {});
    EXPECT_EQ(q.standardError, 0.0);
    EXPECT_GT(q.differenceLumaSigma[1], 0.0f);
    // Linear SE 0.01 at linear 0.502: display SE = slope * 0.01 (slope
    // 1.055 / 2.4 * 0.502^(1/2.4 - 1) = 0.6571), RMS over both pixels.
    const std::vector<float> se = {0, 0, 0, 0.01f, 0.01f, 0.01f};
    const ReferenceNoise n = referenceNoise(frame, se);
    EXPECT_NEAR(n.standardError, std::sqrt(0.5) * 0.6571 * 0.01, 2e-5);
    EXPECT_GT(n.differenceLumaSigma[1], q.differenceLumaSigma[1]);
}

// The band ratio compares the band-passed images themselves: the reference
// against itself is 1, a constant offset stays 1 (no band-pass energy of
// its own), and terraces added to it raise it.
TEST(Banding, BandRatioIsOneForTheReferenceAndRisesWithTerraces) {
    std::vector<float> reference(static_cast<std::size_t>(W * H));
    for (int r = 0; r < H; ++r)
        for (int x = 0; x < W; ++x)
            reference[static_cast<std::size_t>(r * W + x)] =
                0.5f + 0.02f * std::sin(6.2831853f * static_cast<float>(x) / 24.0f);
    const std::vector<std::uint8_t> all(static_cast<std::size_t>(W * H), 1);
    std::vector<float> offset = reference;
    for (float& v : offset) v += 0.03f;
    const std::vector<float> steps = terraced(8);
    const std::vector<float> smooth = ramp(0.0f);
    std::vector<float> bands = reference;
    for (std::size_t i = 0; i < bands.size(); ++i) bands[i] += 2.0f * (steps[i] - smooth[i]);

    EXPECT_NEAR(bandEnergyRatio(reference, reference, all, W, H), 1.0, 1e-9);
    EXPECT_NEAR(bandEnergyRatio(offset, reference, all, W, H), 1.0, 1e-3);
    EXPECT_GT(bandEnergyRatio(bands, reference, all, W, H), 1.1);
    const std::vector<std::uint8_t> none(static_cast<std::size_t>(W * H), 0);
    EXPECT_EQ(bandEnergyRatio(bands, reference, none, W, H), 0.0);
}

// A brighter copy of the reference has proportionally more band-pass
// energy: its band ratio is the brightness factor, its brightness-matched
// ratio 1; terraces still raise the matched ratio.
TEST(Banding, BrightnessMatchedBandRatioCountsStructureOnly) {
    std::vector<float> reference(static_cast<std::size_t>(W * H));
    for (int r = 0; r < H; ++r)
        for (int x = 0; x < W; ++x)
            reference[static_cast<std::size_t>(r * W + x)] =
                0.4f + 0.02f * std::sin(6.2831853f * static_cast<float>(x) / 24.0f);
    const std::vector<std::uint8_t> all(static_cast<std::size_t>(W * H), 1);
    std::vector<float> brighter = reference;
    for (float& v : brighter) v *= 1.2f;
    EXPECT_NEAR(bandEnergyRatio(brighter, reference, all, W, H), 1.2, 1e-4);
    EXPECT_NEAR(brightnessMatchedBandRatio(brighter, reference, all, W, H), 1.0, 1e-4);
    const std::vector<float> steps = terraced(8);
    const std::vector<float> smooth = ramp(0.0f);
    std::vector<float> bands = brighter;
    for (std::size_t i = 0; i < bands.size(); ++i) bands[i] += 2.0f * (steps[i] - smooth[i]);
    EXPECT_GT(brightnessMatchedBandRatio(bands, reference, all, W, H), 1.1);
    const std::vector<std::uint8_t> none(static_cast<std::size_t>(W * H), 0);
    EXPECT_EQ(brightnessMatchedBandRatio(bands, reference, none, W, H), 0.0);
}

}  // namespace
}  // namespace obscura
