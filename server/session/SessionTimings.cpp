#include "obscura/session/SessionTimings.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace obscura {

void RecentSamples::add(std::uint32_t value) {
    mValues[mNext] = value;
    mNext = (mNext + 1) % CAPACITY;
    mCount = std::min(mCount + 1, CAPACITY);
}

std::uint32_t RecentSamples::percentile(double q) const {
    if (mCount == 0) return 0;
    std::vector<std::uint32_t> sorted(mValues.begin(),
                                      mValues.begin() + static_cast<std::ptrdiff_t>(mCount));
    std::sort(sorted.begin(), sorted.end());
    const double rank = std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(mCount));
    const auto index = static_cast<std::size_t>(std::max(rank, 1.0)) - 1;
    return sorted[std::min(index, mCount - 1)];
}

protocol::SessionStats SessionTimings::summary(std::uint64_t framesDropped,
                                               double renderSeconds) const {
    protocol::SessionStats s;
    s.queueWaitP50Us = queueWaitUs.percentile(0.5);
    s.queueWaitP95Us = queueWaitUs.percentile(0.95);
    s.renderP50Us = renderUs.percentile(0.5);
    s.renderP95Us = renderUs.percentile(0.95);
    s.encodeP50Us = encodeUs.percentile(0.5);
    s.encodeP95Us = encodeUs.percentile(0.95);
    s.latencyP50Us = latencyUs.percentile(0.5);
    s.latencyP95Us = latencyUs.percentile(0.95);
    s.sliceP50Us = sliceUs.percentile(0.5);
    s.sliceP95Us = sliceUs.percentile(0.95);
    s.sliceMaxUs = sliceUs.percentile(1.0);
    s.framesRendered = framesRendered;
    s.framesDropped = framesDropped;
    s.renderSeconds = renderSeconds;
    return s;
}

}  // namespace obscura
