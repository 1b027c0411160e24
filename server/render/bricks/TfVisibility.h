#pragma once
// Which ranges of stored values may be visible under a baked TF, as the
// unbricked OccupancyGrid decides: a range is empty when every table entry
// it touches, widened by one for the interpolation between entries, has
// zero opacity. Prefix counts answer that in O(1). A default-constructed
// one knows no TF and calls nothing empty.
#include <algorithm>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/volume/Volume.h"

namespace obscura {

class TfVisibility {
  public:
    TfVisibility() = default;
    // `table`: the TF over f in [0, 1] of `range` (stored values).
    TfVisibility(const std::vector<glm::vec4>& table, ValueRange range)
        : mKnown(true),
          mMin(range.min),
          mSpan(range.max > range.min ? range.max - range.min : 1.0) {
        mVisible.assign(table.size() + 1, 0);
        for (std::size_t i = 0; i < table.size(); ++i)
            mVisible[i + 1] = mVisible[i] + (table[i].a > 0.0f);
    }

    // Every stored value in [lo, hi] is transparent.
    bool empty(double lo, double hi) const {
        if (!mKnown) return false;
        const int n = static_cast<int>(mVisible.size()) - 1;
        if (n <= 0) return true;
        const int a = entryOf(lo, 0, n), b = entryOf(hi, 1, n);
        return mVisible[static_cast<std::size_t>(b) + 1] == mVisible[static_cast<std::size_t>(a)];
    }

  private:
    int entryOf(double v, int extra, int n) const {
        return std::clamp(static_cast<int>((v - mMin) / mSpan * (n - 1)) + extra, 0, n - 1);
    }

    bool mKnown = false;
    double mMin = 0.0;
    double mSpan = 1.0;
    std::vector<int> mVisible;  // entries with opacity among the first i
};

}  // namespace obscura
