#include "obscura/eval/Banding.h"

#include <algorithm>
#include <cmath>

#include "obscura/eval/Convolution.h"
#include "obscura/util/Check.h"

namespace obscura {
namespace {

constexpr double LUMA[3] = {0.2126, 0.7152, 0.0722};

// Both Gaussians on the coarse one's support (3 sigma), so the two kernels
// and their difference share one length.
int bandRadius() {
    return static_cast<int>(std::ceil(3.0 * BANDING_COARSE_SIGMA));
}

}  // namespace

std::vector<float> bandPass(const std::vector<float>& image, int width, int height) {
    const std::vector<float> fine = gaussianKernel(BANDING_FINE_SIGMA, bandRadius());
    const std::vector<float> coarse = gaussianKernel(BANDING_COARSE_SIGMA, bandRadius());
    std::vector<float> out = convolveSeparable(image, width, height, fine, fine);
    const std::vector<float> low = convolveSeparable(image, width, height, coarse, coarse);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] -= low[i];
    return out;
}

double bandPassNoiseGain() {
    // |g1 (x) g1 - g8 (x) g8|^2 = (sum g1^2)^2 - 2 (sum g1 g8)^2 + (sum g8^2)^2.
    const std::vector<float> fine = gaussianKernel(BANDING_FINE_SIGMA, bandRadius());
    const std::vector<float> coarse = gaussianKernel(BANDING_COARSE_SIGMA, bandRadius());
    double ff = 0, fc = 0, cc = 0;
    for (std::size_t i = 0; i < fine.size(); ++i) {
        ff += double(fine[i]) * fine[i];
        fc += double(fine[i]) * coarse[i];
        cc += double(coarse[i]) * coarse[i];
    }
    return std::sqrt(std::max(0.0, ff * ff - 2.0 * fc * fc + cc * cc));
}

BandingScore bandingScore(const std::vector<float>& testLuma,
                          const std::vector<float>& referenceLuma,
                          const std::vector<float>& noiseSigma,
                          const std::vector<std::uint8_t>& covered, int width, int height) {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    OBSCURA_CHECK(testLuma.size() == n && referenceLuma.size() == n && noiseSigma.size() == n &&
                  covered.size() == n);
    std::vector<float> difference(n);
    for (std::size_t i = 0; i < n; ++i) difference[i] = testLuma[i] - referenceLuma[i];
    const std::vector<float> band = bandPass(difference, width, height);
    double bandSum = 0, noiseSum = 0;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!covered[i]) continue;
        bandSum += double(band[i]) * band[i];
        noiseSum += double(noiseSigma[i]) * noiseSigma[i];
        ++count;
    }
    BandingScore s;
    if (count == 0) return s;
    s.bandRms = std::sqrt(bandSum / static_cast<double>(count));
    // White noise of locally constant sigma: the band-pass scales it by the
    // kernel's L2 norm.
    s.noiseRms = std::sqrt(noiseSum / static_cast<double>(count)) * bandPassNoiseGain();
    s.ratio = s.noiseRms > 0.0 ? s.bandRms / s.noiseRms : 0.0;
    return s;
}

double bandEnergyRatio(const std::vector<float>& testLuma, const std::vector<float>& referenceLuma,
                       const std::vector<std::uint8_t>& covered, int width, int height) {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    OBSCURA_CHECK(testLuma.size() == n && referenceLuma.size() == n && covered.size() == n);
    const std::vector<float> test = bandPass(testLuma, width, height);
    const std::vector<float> reference = bandPass(referenceLuma, width, height);
    double testSum = 0, referenceSum = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (!covered[i]) continue;
        testSum += double(test[i]) * test[i];
        referenceSum += double(reference[i]) * reference[i];
    }
    return referenceSum > 0.0 ? std::sqrt(testSum / referenceSum) : 0.0;
}

double brightnessMatchedBandRatio(const std::vector<float>& testLuma,
                                  const std::vector<float>& referenceLuma,
                                  const std::vector<std::uint8_t>& covered, int width, int height) {
    const double ratio = bandEnergyRatio(testLuma, referenceLuma, covered, width, height);
    double testSum = 0, referenceSum = 0;
    for (std::size_t i = 0; i < covered.size(); ++i) {
        if (!covered[i]) continue;
        testSum += testLuma[i];
        referenceSum += referenceLuma[i];
    }
    return testSum > 0.0 && referenceSum > 0.0 ? ratio * referenceSum / testSum : 0.0;
}

std::vector<std::uint8_t> coveredPixels(ImageView reference, glm::vec3 background) {
    const std::size_t n =
        static_cast<std::size_t>(reference.width) * static_cast<std::size_t>(reference.height);
    std::vector<std::uint8_t> covered(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t c = 0; c < 3; ++c) {
            const double bg = std::clamp(double(background[static_cast<int>(c)]), 0.0, 1.0) * 255.0;
            if (std::abs(reference.rgba[i * 4 + c] - bg) > 1.0) covered[i] = 1;
        }
    return covered;
}

ReferenceNoise referenceNoise(ImageView reference, const std::vector<float>& linearStandardError) {
    const std::size_t n =
        static_cast<std::size_t>(reference.width) * static_cast<std::size_t>(reference.height);
    OBSCURA_CHECK(linearStandardError.empty() || linearStandardError.size() == n * 3);
    // Rounding to 8 bits: uniform error of width 1/255, variance q^2 / 12.
    constexpr double quantisationVariance = 1.0 / (255.0 * 255.0 * 12.0);
    ReferenceNoise noise;
    noise.differenceLumaSigma.resize(n);
    double seSum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        double seLuma = 0.0, quantisedLuma = 0.0;
        for (std::size_t c = 0; c < 3; ++c) {
            const double slope = srgbSlope(reference.rgba[i * 4 + c] / 255.0);
            const double se = linearStandardError.empty() ? 0.0 : linearStandardError[i * 3 + c];
            seLuma += LUMA[c] * slope * se;
            quantisedLuma += LUMA[c] * LUMA[c] * slope * slope * quantisationVariance;
            seSum += slope * slope * se * se;
        }
        noise.differenceLumaSigma[i] =
            static_cast<float>(std::sqrt(seLuma * seLuma + 2.0 * quantisedLuma));
    }
    noise.standardError = n == 0 ? 0.0 : std::sqrt(seSum / (3.0 * static_cast<double>(n)));
    return noise;
}

}  // namespace obscura
