#include "obscura/session/SlicePlanner.h"

#include <algorithm>
#include <cmath>

namespace obscura {

void SliceCost::add(std::chrono::nanoseconds took, double pixels, double stepVoxels) {
    if (!(pixels > 0.0) || !(stepVoxels > 0.0) || took.count() <= 0) return;
    const double sample = static_cast<double>(took.count()) * stepVoxels / pixels;
    // Half the weight on the newest: a change of method is learnt in a few
    // slices, and one slow slice (a structure built) is forgotten as fast.
    mEstimate = mEstimate ? 0.5 * *mEstimate + 0.5 * sample : sample;
}

int sliceRows(const SliceCost& cost, int width, int rowsLeft, double stepVoxels,
              std::chrono::nanoseconds budget) {
    if (rowsLeft <= 1 || width <= 0 || budget.count() <= 0 || !(stepVoxels > 0.0))
        return std::max(rowsLeft, 1);
    double rows = SLICE_PROBE_PIXELS / width;
    if (const auto ns = cost.nsPerPixelSample(); ns && *ns > 0.0) {
        const double rowNs = *ns * width / stepVoxels;
        rows = static_cast<double>(budget.count()) / rowNs;
    }
    rows = std::max(rows, SLICE_MIN_PIXELS / width);
    if (!(rows * SLICE_TAIL_TOLERANCE < rowsLeft)) return rowsLeft;  // also NaN and infinity
    return std::clamp(static_cast<int>(std::floor(rows)), 1, rowsLeft);
}

int sweepBands(const SliceCost& cost, int width, int height, std::chrono::nanoseconds budget) {
    if (budget.count() <= 0 || width <= 0 || height <= 1) return 1;
    const double pixels = static_cast<double>(width) * static_cast<double>(height);
    double bands = pixels / SWEEP_PROBE_PIXEL_STEPS;
    if (const auto ns = cost.nsPerPixelSample(); ns && *ns > 0.0)
        bands = *ns * pixels / (0.5 * static_cast<double>(budget.count()));
    const int most = std::min(height, SWEEP_MAX_BANDS);
    if (!(bands < most)) return most;  // also NaN and infinity
    return std::clamp(static_cast<int>(std::ceil(bands)), 1, most);
}

int sweepSteps(const SliceCost& cost, double stepPixels, std::chrono::nanoseconds budget) {
    if (budget.count() <= 0 || !(stepPixels > 0.0)) return 0;
    double steps = SWEEP_PROBE_PIXEL_STEPS / stepPixels;
    if (const auto ns = cost.nsPerPixelSample(); ns && *ns > 0.0)
        steps = static_cast<double>(budget.count()) / (*ns * stepPixels);
    steps = std::max(steps, SWEEP_MIN_PIXEL_STEPS / stepPixels);
    // Capped well below INT_MAX (also NaN and infinity); a sweep has fewer.
    constexpr double MOST = 1 << 30;
    if (!(steps < MOST)) return static_cast<int>(MOST);
    return std::max(1, static_cast<int>(std::floor(steps)));
}

}  // namespace obscura
