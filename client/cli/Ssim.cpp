#include "Ssim.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace obscura::cli {

namespace {

constexpr int RADIUS = 5;  // 11 taps

std::array<double, 2 * RADIUS + 1> gaussian() {
    std::array<double, 2 * RADIUS + 1> w{};
    double sum = 0.0;
    for (int i = -RADIUS; i <= RADIUS; ++i) {
        w[i + RADIUS] = std::exp(-i * i / (2 * 1.5 * 1.5));
        sum += w[i + RADIUS];
    }
    for (double& x : w) x /= sum;
    return w;
}

// Separable Gaussian blur with clamped edges.
std::vector<double> blur(const std::vector<double>& in, int width, int height) {
    static const auto w = gaussian();
    std::vector<double> tmp(in.size()), out(in.size());
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double s = 0.0;
            for (int k = -RADIUS; k <= RADIUS; ++k) {
                const int xx = std::clamp(x + k, 0, width - 1);
                s += w[k + RADIUS] * in[static_cast<std::size_t>(y) * width + xx];
            }
            tmp[static_cast<std::size_t>(y) * width + x] = s;
        }
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            double s = 0.0;
            for (int k = -RADIUS; k <= RADIUS; ++k) {
                const int yy = std::clamp(y + k, 0, height - 1);
                s += w[k + RADIUS] * tmp[static_cast<std::size_t>(yy) * width + x];
            }
            out[static_cast<std::size_t>(y) * width + x] = s;
        }
    return out;
}

std::vector<double> luma(std::span<const std::uint8_t> rgba, std::size_t pixels) {
    std::vector<double> y(pixels);
    for (std::size_t i = 0; i < pixels; ++i)
        y[i] = 0.299 * rgba[4 * i] + 0.587 * rgba[4 * i + 1] + 0.114 * rgba[4 * i + 2];
    return y;
}

}  // namespace

double ssimRgba(std::span<const std::uint8_t> a, std::span<const std::uint8_t> b, int width,
                int height) {
    const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
    if (width < 1 || height < 1 || a.size() < n * 4 || b.size() < n * 4) return 0.0;
    const auto x = luma(a, n), y = luma(b, n);
    std::vector<double> xx(n), yy(n), xy(n);
    for (std::size_t i = 0; i < n; ++i) {
        xx[i] = x[i] * x[i];
        yy[i] = y[i] * y[i];
        xy[i] = x[i] * y[i];
    }
    const auto mx = blur(x, width, height), my = blur(y, width, height);
    const auto sxx = blur(xx, width, height), syy = blur(yy, width, height),
               sxy = blur(xy, width, height);
    const double c1 = (0.01 * 255) * (0.01 * 255), c2 = (0.03 * 255) * (0.03 * 255);
    double sum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i];
        const double cov = sxy[i] - mx[i] * my[i];
        sum += ((2 * mx[i] * my[i] + c1) * (2 * cov + c2)) /
               ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    }
    return sum / static_cast<double>(n);
}

}  // namespace obscura::cli
