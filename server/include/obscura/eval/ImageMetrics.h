#pragma once
// Image error metrics for the evaluation harness (METHODS.md section 7).
// Images are RGBA8 display-referred (sRGB-encoded) frames, top row first;
// metrics use the RGB channels scaled to [0,1].
#include <cstdint>
#include <vector>

namespace obscura {

struct ImageView {
    int width = 0;
    int height = 0;
    const std::uint8_t* rgba = nullptr;
};

struct ImageErrors {
    double rmse = 0.0;  // root mean square error, [0,1] units
    double psnr = 0.0;  // dB, against peak 1.0; capped at 100 for identical images
    double ssim = 1.0;  // mean SSIM of luma, 8x8 Gaussian-weighted windows (Wang et al. 2004)
    double meanAbs = 0.0;
    double maxAbs = 0.0;
};

// Both images must have equal size (checked).
ImageErrors compareImages(ImageView a, ImageView b);

// Mean absolute RGB difference between two frames, [0,1] units (flicker).
double meanAbsoluteDifference(ImageView a, ImageView b);

// |a-b| scaled by `gain`, as an RGBA8 image (alpha 255), for reports.
std::vector<std::uint8_t> differenceImage(ImageView a, ImageView b, double gain = 4.0);

// Fraction of pixels whose RGB equals the first pixel (blank-frame detection).
double uniformFraction(ImageView a);

}  // namespace obscura
