// The compute-shader path of lhist's Eq. 2 (LocalHistogramsGpu,
// shaders/lhist_histograms.comp) against the CPU path it replaces
// (LocalHistogramKernel + HistogramPacking::pack), the reference. Its speed
// is a benchmark (obscura-lhist --gpu-eq2), not a test.
#include <gtest/gtest.h>

#include <cmath>

#include "GlTestSupport.h"
#include "render/lhist/LocalHistogramsGpu.h"

namespace obscura {
namespace {

// A volume with structure at every scale (a sphere, a slab, a ramp and a
// hashed noise), anisotropic or not, so gradients point everywhere and
// many offsets lie near the split plane.
Volume testVolume(glm::ivec3 dims, glm::dvec3 spacing) {
    Volume v(dims, ScalarType::UInt8);
    v.spacing = spacing;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const glm::vec3 c = glm::vec3(x, y, z) - glm::vec3(dims) * 0.4f;
                double value = glm::length(c) < 5.0f ? 200.0 : 20.0;
                if (y > dims.y * 2 / 3) value = 120.0;
                value += 2.0 * x + static_cast<double>((x * 73 + y * 151 + z * 37) % 17);
                v.setValue(x, y, z, std::min(value, 255.0));
            }
    v.invalidateCache();
    return v;
}

// Largest |GPU - CPU| over every voxel's packed histograms, and the largest
// CPU value (the scale of the tolerance).
void compareWithCpu(const Volume& volume, int radius) {
    const int bins = 256;
    const BinnedVolume binned(volume, bins);
    std::vector<double> global(bins, 0.0);
    for (std::size_t i = 0; i < volume.voxelCount(); ++i) global[binned.binAt(i)] += 1.0;
    const HistogramPacking packing(global, 32);
    const LocalHistogramKernel kernel(binned, radius, volume.spacing);
    auto gpu = LocalHistogramsGpu::create(binned, kernel, packing, volume.spacing);
    ASSERT_TRUE(gpu) << gpu.message();
    const glm::ivec3 d = volume.dims;
    const int packed = packing.packedBins();
    // Two slabs, so the slab offset is exercised too.
    const int split = d.z / 2;
    auto lower = gpu->compute(0, split);
    auto upper = gpu->compute(split, d.z);
    ASSERT_TRUE(lower && upper);
    std::vector<float> all = *lower;
    all.insert(all.end(), upper->begin(), upper->end());
    ASSERT_EQ(all.size(), volume.voxelCount() * 2 * static_cast<std::size_t>(packed));

    SparseHistogram forward(bins), backward(bins);
    std::vector<float> cpu(2 * static_cast<std::size_t>(packed));
    double worst = 0.0, largest = 0.0;
    std::size_t i = 0;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x, ++i) {
                kernel.compute(x, y, z, forward, backward);
                packing.pack(forward, cpu.data());
                packing.pack(backward, cpu.data() + packed);
                for (std::size_t k = 0; k < cpu.size(); ++k) {
                    worst = std::max(
                        worst, std::abs(static_cast<double>(all[i * cpu.size() + k]) - cpu[k]));
                    largest = std::max(largest, static_cast<double>(cpu[k]));
                }
            }
    std::printf("r=%d spacing %.1f,%.1f,%.1f: largest |GPU - CPU| %.3g (largest value %.3g)\n",
                radius, volume.spacing.x, volume.spacing.y, volume.spacing.z, worst, largest);
    EXPECT_GT(largest, 0.05);
    // Float sums of up to a few hundred terms in another order: 1e-5 of the
    // largest value. A misclassified offset (hemisphere) or a wrong bin costs
    // at least w / (hemisphere voxels), orders of magnitude more.
    EXPECT_LE(worst, 1e-5 * largest);
}

TEST(LhistGpuGLTest, PackedHistogramsMatchTheCpuPathIsotropic) {
    compareWithCpu(testVolume({20, 18, 16}, {1.0, 1.0, 1.0}), 3);
}

TEST(LhistGpuGLTest, PackedHistogramsMatchTheCpuPathAnisotropic) {
    compareWithCpu(testVolume({22, 17, 12}, {1.0, 1.5, 2.5}), 4);
}

}  // namespace
}  // namespace obscura
