#include "obscura/eval/ImageMetrics.h"

#include <algorithm>
#include <cmath>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "obscura/util/Check.h"

namespace obscura {
namespace {

OIIO::ImageBuf wrap(ImageView v) {
    // OIIO reads the caller's buffer in place (no copy).
    OIIO::ImageSpec spec(v.width, v.height, 4, OIIO::TypeDesc::UINT8);
    return OIIO::ImageBuf(spec, const_cast<std::uint8_t*>(v.rgba));
}

std::vector<double> luma(ImageView v) {
    std::vector<double> y(static_cast<std::size_t>(v.width) * static_cast<std::size_t>(v.height));
    for (std::size_t i = 0; i < y.size(); ++i)
        y[i] = (0.2126 * v.rgba[i * 4] + 0.7152 * v.rgba[i * 4 + 1] + 0.0722 * v.rgba[i * 4 + 2]) /
               255.0;
    return y;
}

// SSIM (Wang, Bovik, Sheikh, Simoncelli 2004) with an 11x11 Gaussian window,
// sigma 1.5, K1 = 0.01, K2 = 0.03, dynamic range 1; windows clipped at the
// border.
double ssim(ImageView a, ImageView b) {
    const std::vector<double> x = luma(a), y = luma(b);
    const int w = a.width, h = a.height;
    constexpr int RADIUS = 5;
    double kernel[2 * RADIUS + 1];
    for (int i = -RADIUS; i <= RADIUS; ++i)
        kernel[i + RADIUS] = std::exp(-(i * i) / (2.0 * 1.5 * 1.5));
    const double c1 = 0.01 * 0.01, c2 = 0.03 * 0.03;
    double total = 0.0;
    for (int py = 0; py < h; ++py)
        for (int px = 0; px < w; ++px) {
            double sw = 0, mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
            for (int dy = -RADIUS; dy <= RADIUS; ++dy) {
                const int yy = py + dy;
                if (yy < 0 || yy >= h) continue;
                for (int dx = -RADIUS; dx <= RADIUS; ++dx) {
                    const int xx = px + dx;
                    if (xx < 0 || xx >= w) continue;
                    const double k = kernel[dy + RADIUS] * kernel[dx + RADIUS];
                    const std::size_t i =
                        static_cast<std::size_t>(yy) * static_cast<std::size_t>(w) +
                        static_cast<std::size_t>(xx);
                    sw += k;
                    mx += k * x[i];
                    my += k * y[i];
                    sxx += k * x[i] * x[i];
                    syy += k * y[i] * y[i];
                    sxy += k * x[i] * y[i];
                }
            }
            mx /= sw;
            my /= sw;
            const double vx = std::max(0.0, sxx / sw - mx * mx);
            const double vy = std::max(0.0, syy / sw - my * my);
            const double cxy = sxy / sw - mx * my;
            total +=
                ((2 * mx * my + c1) * (2 * cxy + c2)) / ((mx * mx + my * my + c1) * (vx + vy + c2));
        }
    return total / (static_cast<double>(w) * static_cast<double>(h));
}

}  // namespace

ImageErrors compareImages(ImageView a, ImageView b) {
    OBSCURA_CHECK(a.width == b.width && a.height == b.height);
    ImageErrors e;
    const OIIO::ImageBuf ba = wrap(a), bb = wrap(b);
    const OIIO::ROI rgb(0, a.width, 0, a.height, 0, 1, 0, 3);
    const auto result = OIIO::ImageBufAlgo::compare(ba, bb, 0.0f, 0.0f, rgb);
    e.rmse = result.rms_error;
    e.psnr = e.rmse > 0.0 ? std::min(100.0, 20.0 * std::log10(1.0 / e.rmse)) : 100.0;
    e.meanAbs = result.meanerror;
    e.maxAbs = result.maxerror;
    e.ssim = ssim(a, b);
    return e;
}

double meanAbsoluteDifference(ImageView a, ImageView b) {
    OBSCURA_CHECK(a.width == b.width && a.height == b.height);
    const std::size_t pixels =
        static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
    double sum = 0.0;
    for (std::size_t i = 0; i < pixels; ++i)
        for (std::size_t c = 0; c < 3; ++c)
            sum += std::abs(int(a.rgba[i * 4 + c]) - int(b.rgba[i * 4 + c]));
    return sum / (255.0 * 3.0 * static_cast<double>(pixels));
}

std::vector<std::uint8_t> differenceImage(ImageView a, ImageView b, double gain) {
    OBSCURA_CHECK(a.width == b.width && a.height == b.height);
    std::vector<std::uint8_t> out(
        static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height) * 4, 255);
    for (std::size_t i = 0; i < out.size(); i += 4)
        for (std::size_t c = 0; c < 3; ++c)
            out[i + c] = static_cast<std::uint8_t>(
                std::min(255.0, gain * std::abs(int(a.rgba[i + c]) - int(b.rgba[i + c]))));
    return out;
}

double uniformFraction(ImageView a) {
    const std::size_t pixels =
        static_cast<std::size_t>(a.width) * static_cast<std::size_t>(a.height);
    if (pixels == 0) return 1.0;
    std::size_t same = 0;
    for (std::size_t i = 0; i < pixels; ++i)
        if (std::abs(int(a.rgba[i * 4]) - int(a.rgba[0])) <= 1 &&
            std::abs(int(a.rgba[i * 4 + 1]) - int(a.rgba[1])) <= 1 &&
            std::abs(int(a.rgba[i * 4 + 2]) - int(a.rgba[2])) <= 1)
            ++same;
    return static_cast<double>(same) / static_cast<double>(pixels);
}

}  // namespace obscura
