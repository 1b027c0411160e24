#pragma once
// Mean SSIM of two RGBA8 images' luma (Rec. 601 weights), 11x11 Gaussian
// windows with sigma 1.5 and the constants of Wang, Bovik, Sheikh and
// Simoncelli, "Image quality assessment: from error visibility to
// structural similarity", IEEE TIP 13(4), 2004. The server's evaluation
// harness computes the same index; the client cannot link server code, so
// the CLI has its own.
#include <cstdint>
#include <span>

namespace obscura::cli {

// Both images width x height, top row first; 1 for identical images.
double ssimRgba(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b, int width,
                int height);

}  // namespace obscura::cli
