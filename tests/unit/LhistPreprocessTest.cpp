// CPU tests of the lhist preprocessing (METHODS.md section 3 steps 1-2):
// local histograms against their definition, packing, LBG and assignment.
#include "render/lhist/LhistPreprocess.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "obscura/volume/DemoVolumes.h"
#include "render/lhist/HistogramPacking.h"
#include "render/lhist/LocalHistograms.h"
#include "render/lhist/VectorQuantiser.h"

namespace obscura {
namespace {

// A bright ball in a dark cube, plus a little ramp so the histograms vary.
Volume makeBall(int size, glm::dvec3 spacing = glm::dvec3(1.0)) {
    Volume v(glm::ivec3(size), ScalarType::UInt8);
    v.spacing = spacing;
    const glm::vec3 c(0.5f * (size - 1));
    for (int z = 0; z < size; ++z)
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const float d = glm::length(glm::vec3(x, y, z) - c);
                const double value = d < 0.3f * size ? 200.0 : 20.0 + 2.0 * x;
                v.setValue(x, y, z, value);
            }
    v.setValue(0, 0, 0, 0.0);
    v.setValue(1, 0, 0, 255.0);
    v.invalidateCache();
    return v;
}

TEST(LhistPreprocess, ProducesIdsInRangeAndCodebookOfTheRightShape) {
    const Volume volume = makeBall(20);
    LhistParameters p;
    p.radius = 2;
    p.clusters = 16;
    p.trainingSamples = 2000;
    p.lbgIterations = 6;
    double lastFraction = -1.0;
    bool monotone = true;
    auto result = computeClusteredHistograms(
        volume, p,
        [&](double f, std::string_view) {
            monotone = monotone && f >= lastFraction;
            lastFraction = f;
        },
        nullptr);
    ASSERT_TRUE(result) << result.message();
    const ClusteredHistograms& h = **result;
    EXPECT_EQ(h.dims, volume.dims);
    EXPECT_EQ(h.clusters, 16);
    EXPECT_EQ(h.bins, 256);
    ASSERT_EQ(h.codebook.size(), 16u * 256u);
    ASSERT_EQ(h.forwardIds.size(), volume.voxelCount());
    for (std::uint16_t id : h.forwardIds) ASSERT_LT(id, 16);
    for (std::uint16_t id : h.backwardIds) ASSERT_LT(id, 16);
    EXPECT_TRUE(monotone);
    EXPECT_GT(lastFraction, 0.9);
}

}  // namespace
}  // namespace obscura
