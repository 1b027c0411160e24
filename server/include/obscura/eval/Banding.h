#pragma once
// Banding score (docs/methods/evaluation.md, "Banding"): the energy of the
// display-luma difference image - reference in a band-pass of structure
// sizes 2-16 px, over the pixels the reference covers, relative to the
// energy that band-pass gives the noise a perfect method's difference would
// show (the reference's standard error and the 8-bit quantisation of both
// frames). About 1: indistinguishable from that noise.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "obscura/eval/DisplayImage.h"

namespace obscura {

// Difference of Gaussians G(sigma 1 px) - G(sigma 8 px): structures of
// width 2 sigma from 2 to 16 px (half-amplitude periods about 5 and 45 px).
inline constexpr double BANDING_FINE_SIGMA = 1.0;
inline constexpr double BANDING_COARSE_SIGMA = 8.0;

struct BandingScore {
    double bandRms = 0.0;   // RMS of the band-passed difference over covered pixels
    double noiseRms = 0.0;  // RMS the band-pass gives the expected noise there
    double ratio = 0.0;     // bandRms / noiseRms; 0 without covered pixels
};

// One float per pixel, top row first: the two display lumas, the standard
// deviation of their difference expected from noise alone, and the pixels
// counted (nonzero). All of width x height (checked).
BandingScore bandingScore(const std::vector<float>& testLuma,
                          const std::vector<float>& referenceLuma,
                          const std::vector<float>& noiseSigma,
                          const std::vector<std::uint8_t>& covered, int width, int height);

// The issue-18 form of "banding relative to the reference's own": RMS over
// the covered pixels of the band-passed display luma of the test image,
// divided by that of the reference image (not of their difference). About
// 1: no more structure at 2-16 px than the reference has; terraces, rings
// and speckle the reference lacks raise it; it is insensitive to a smooth
// bias such as a missing soft shadow. 0 without covered pixels.
double bandEnergyRatio(const std::vector<float>& testLuma, const std::vector<float>& referenceLuma,
                       const std::vector<std::uint8_t>& covered, int width, int height);

// bandEnergyRatio divided by the ratio of the two images' mean display luma
// over the covered pixels. The band-pass of an image k times brighter is k
// times larger, so a method brighter than the reference (no shadows, or
// weaker ones) has a band ratio above 1 with the reference's structure and
// no more; this form counts structure only. 0 without covered pixels or
// where either mean is 0.
double brightnessMatchedBandRatio(const std::vector<float>& testLuma,
                                  const std::vector<float>& referenceLuma,
                                  const std::vector<std::uint8_t>& covered, int width, int height);

// The band-pass itself, and the L2 norm of its 2-D kernel (the factor by
// which it scales the standard deviation of white noise).
std::vector<float> bandPass(const std::vector<float>& image, int width, int height);
double bandPassNoiseGain();

// Pixels where the reference differs from the background by more than
// 1/255 in some channel.
std::vector<std::uint8_t> coveredPixels(ImageView reference, glm::vec3 background);

// Noise of a reference frame in display units. `linearStandardError` holds
// the progressive reference's standard error per pixel and RGB channel
// (linear, top row first), or is empty for a deterministic reference.
struct ReferenceNoise {
    // Per pixel: standard deviation of (perfect method - reference) in
    // display luma: the reference's standard error carried through the sRGB
    // slope (channels taken as fully correlated, an upper bound) and the
    // 8-bit quantisation of both frames (uniform, 1/255 linear).
    std::vector<float> differenceLumaSigma;
    // RMS over all pixels and RGB channels of the reference's standard error
    // in display units: what its noise alone adds to an RMSE.
    double standardError = 0.0;
};
ReferenceNoise referenceNoise(ImageView reference, const std::vector<float>& linearStandardError);

}  // namespace obscura
