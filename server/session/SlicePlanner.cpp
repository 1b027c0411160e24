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
    if (!(rows < rowsLeft)) return rowsLeft;  // also NaN and infinity
    return std::clamp(static_cast<int>(std::floor(rows)), 1, rowsLeft);
}

int sweepSteps(const SliceCost& cost, double pixels, std::chrono::nanoseconds budget) {
    if (budget.count() <= 0 || !(pixels > 0.0)) return 0;
    double steps = SWEEP_PROBE_PIXEL_STEPS / pixels;
    if (const auto ns = cost.nsPerPixelSample(); ns && *ns > 0.0)
        steps = static_cast<double>(budget.count()) / (*ns * pixels);
    steps = std::max(steps, SWEEP_MIN_PIXEL_STEPS / pixels);
    // Capped well below INT_MAX (also NaN and infinity): a sweep has at most
    // 16 passes of 8192 slices.
    constexpr double MOST = 1 << 20;
    if (!(steps < MOST)) return static_cast<int>(MOST);
    return std::max(1, static_cast<int>(std::floor(steps)));
}

}  // namespace obscura
