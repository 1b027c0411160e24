#include "render/lhist/ClusteredHistograms.h"

namespace obscura {

std::string LhistParameters::cacheKey() const {
    return "r" + std::to_string(radius) + "-b" + std::to_string(bins) + "-nc" +
           std::to_string(clusters) + "-p" + std::to_string(packedBins) + "-t" +
           std::to_string(trainingSamples) + "-i" + std::to_string(lbgIterations) + "-s" +
           std::to_string(seed);
}

Status LhistParameters::validate() const {
    auto bad = [](const std::string& what) {
        return makeError("LhistParameters::validate(): " + what);
    };
    if (radius < 1 || radius > 32)
        return bad("radius " + std::to_string(radius) + " outside 1..32");
    if (bins < 2 || bins > 4096) return bad("bins " + std::to_string(bins) + " outside 2..4096");
    if (clusters < 1 || clusters > 65535)
        return bad("clusters " + std::to_string(clusters) + " outside 1..65535");
    if (packedBins < 1 || packedBins > bins)
        return bad("packedBins " + std::to_string(packedBins) + " outside 1..bins (" +
                   std::to_string(bins) + ")");
    if (trainingSamples < 1) return bad("trainingSamples must be at least 1");
    if (lbgIterations < 1 || lbgIterations > 1000)
        return bad("lbgIterations " + std::to_string(lbgIterations) + " outside 1..1000");
    return {};
}

}  // namespace obscura
