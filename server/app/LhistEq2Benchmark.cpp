#include "LhistEq2Benchmark.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

#include "GlSession.h"
#include "render/lhist/LocalHistogramsGpu.h"

namespace obscura {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Slices per GPU dispatch: the slab's output within the class's limit.
int slabSlices(glm::ivec3 dims, int packed) {
    const std::size_t perSlice = static_cast<std::size_t>(dims.x) * dims.y * 2 * packed;
    return static_cast<int>(std::clamp<std::size_t>(
        LocalHistogramsGpu::MAX_SLAB_FLOATS / 4 / std::max<std::size_t>(perSlice, 1), 1,
        static_cast<std::size_t>(dims.z)));
}

// The CPU path of every voxel, slices split over the threads.
std::vector<float> cpuHistograms(const BinnedVolume& binned, const LocalHistogramKernel& kernel,
                                 const HistogramPacking& packing, int threads) {
    const glm::ivec3 d = binned.dims();
    const std::size_t row = 2 * static_cast<std::size_t>(packing.packedBins());
    std::vector<float> out(static_cast<std::size_t>(d.x) * d.y * d.z * row);
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t)
        workers.emplace_back([&, t] {
            SparseHistogram forward(binned.bins()), backward(binned.bins());
            for (int z = d.z * t / threads; z < d.z * (t + 1) / threads; ++z)
                for (int y = 0; y < d.y; ++y)
                    for (int x = 0; x < d.x; ++x) {
                        float* p = &out[binned.index(x, y, z) * row];
                        kernel.compute(x, y, z, forward, backward);
                        packing.pack(forward, p);
                        packing.pack(backward, p + row / 2);
                    }
        });
    for (std::thread& w : workers) w.join();
    return out;
}

}  // namespace

int runLhistEq2Benchmark(const Volume& volume, const LhistParameters& parameters, int threads,
                         const std::string& device) {
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    auto context = openGlSession(device);
    if (!context) {
        std::fprintf(stderr, "obscura-lhist: %s\n", context.message().c_str());
        return 5;
    }
    const BinnedVolume binned(volume, parameters.bins);
    std::vector<double> global(static_cast<std::size_t>(parameters.bins), 0.0);
    for (std::size_t i = 0; i < volume.voxelCount(); ++i) global[binned.binAt(i)] += 1.0;
    const HistogramPacking packing(global, parameters.packedBins);
    const LocalHistogramKernel kernel(binned, parameters.radius, volume.spacing);

    auto start = Clock::now();
    const std::vector<float> cpu = cpuHistograms(binned, kernel, packing, threads);
    const double cpuSeconds = secondsSince(start);

    start = Clock::now();
    auto gpu = LocalHistogramsGpu::create(binned, kernel, packing, volume.spacing);
    if (!gpu) {
        std::fprintf(stderr, "obscura-lhist: %s\n", gpu.message().c_str());
        return 5;
    }
    const double uploadSeconds = secondsSince(start);
    const glm::ivec3 d = volume.dims;
    const int slab = slabSlices(d, packing.packedBins());
    double worst = 0.0, largest = 0.0;
    double gpuSeconds = 0.0;
    for (int z = 0; z < d.z; z += slab) {
        start = Clock::now();
        auto part = gpu->compute(z, std::min(z + slab, d.z));  // includes the readback
        gpuSeconds += secondsSince(start);
        if (!part) {
            std::fprintf(stderr, "obscura-lhist: %s\n", part.message().c_str());
            return 5;
        }
        const std::size_t base = binned.index(0, 0, z) * 2 * packing.packedBins();
        for (std::size_t i = 0; i < part->size(); ++i) {
            worst = std::max(worst, static_cast<double>(std::abs((*part)[i] - cpu[base + i])));
            largest = std::max(largest, static_cast<double>(cpu[base + i]));
        }
    }
    std::printf(
        "Eq. 2 + packing, %dx%dx%d r=%d (%zu offsets) bins=%d packed=%d: CPU %.3f s (%d "
        "threads), GPU %.3f s (+ %.3f s upload; %d slices per dispatch), GPU/CPU %.3f; largest "
        "|GPU - CPU| %.3g of largest value %.3g\n",
        d.x, d.y, d.z, parameters.radius, kernel.offsetCount(), parameters.bins,
        packing.packedBins(), cpuSeconds, threads, gpuSeconds, uploadSeconds, slab,
        gpuSeconds / cpuSeconds, worst, largest);
    return worst <= 1e-5 * largest ? 0 : 6;
}

}  // namespace obscura
