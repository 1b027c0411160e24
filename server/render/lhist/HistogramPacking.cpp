#include "render/lhist/HistogramPacking.h"

#include <algorithm>
#include <map>

namespace obscura {

HistogramPacking::HistogramPacking(const std::vector<double>& global, int packedBins)
    : mPackedBins(std::clamp(packedBins, 1, static_cast<int>(global.size()))) {
    // Current bins: their content and, per original bin, its shares in them.
    std::vector<double> content = global;
    std::vector<std::map<int, double>> shares(global.size());  // original -> current bin
    for (std::size_t b = 0; b < global.size(); ++b) shares[b][static_cast<int>(b)] = 1.0;
    while (static_cast<int>(content.size()) > mPackedBins) {
        // The smallest bin (the first of equals, so the scheme is stable).
        const int s =
            static_cast<int>(std::min_element(content.begin(), content.end()) - content.begin());
        const int n = static_cast<int>(content.size());
        const bool hasLeft = s > 0;
        const bool hasRight = s + 1 < n;
        const double leftPart = hasLeft && hasRight ? 0.5 : (hasLeft ? 1.0 : 0.0);
        const double rightPart = 1.0 - leftPart;
        if (hasLeft)
            content[static_cast<std::size_t>(s - 1)] +=
                leftPart * content[static_cast<std::size_t>(s)];
        if (hasRight)
            content[static_cast<std::size_t>(s + 1)] +=
                rightPart * content[static_cast<std::size_t>(s)];
        content.erase(content.begin() + s);
        for (auto& map : shares) {
            std::map<int, double> next;
            for (const auto& [bin, fraction] : map) {
                if (bin < s) {
                    next[bin] += fraction;
                } else if (bin > s) {
                    next[bin - 1] += fraction;
                } else {
                    if (leftPart > 0.0) next[s - 1] += leftPart * fraction;
                    if (rightPart > 0.0) next[s] += rightPart * fraction;  // s+1 renumbered to s
                }
            }
            map = std::move(next);
        }
    }
    mTargets.resize(global.size());
    for (std::size_t b = 0; b < global.size(); ++b)
        for (const auto& [bin, fraction] : shares[b])
            mTargets[b].push_back({static_cast<std::uint16_t>(bin), static_cast<float>(fraction)});
}

void HistogramPacking::pack(const SparseHistogram& histogram, float* out) const {
    std::fill(out, out + mPackedBins, 0.0f);
    for (std::uint16_t b : histogram.touched()) {
        const float w = histogram.weight(b);
        for (const Share& s : mTargets[b]) out[s.packed] += s.fraction * w;
    }
}

void HistogramPacking::pack(const std::vector<float>& dense, float* out) const {
    std::fill(out, out + mPackedBins, 0.0f);
    for (std::size_t b = 0; b < dense.size(); ++b)
        if (dense[b] != 0.0f)
            for (const Share& s : mTargets[b]) out[s.packed] += s.fraction * dense[b];
}

}  // namespace obscura
