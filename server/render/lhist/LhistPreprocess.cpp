#include "render/lhist/LhistPreprocess.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <random>
#include <thread>
#include <unordered_set>

#include "render/lhist/CodewordNeighbours.h"
#include "render/lhist/HistogramPacking.h"
#include "render/lhist/LocalHistograms.h"
#include "render/lhist/VectorQuantiser.h"

namespace obscura {

namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point start) {
    return std::chrono::duration<double>(Clock::now() - start).count();
}

// Runs fn(begin, end, worker) over [0, count) on `threads` workers.
template <typename Fn>
void runParallel(std::size_t count, int threads, Fn fn) {
    std::vector<std::thread> pool;
    threads =
        std::max(1, std::min<int>(threads, static_cast<int>(std::max<std::size_t>(count, 1))));
    for (int t = 0; t < threads; ++t) {
        const std::size_t begin =
            count * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
        const std::size_t end =
            count * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
        pool.emplace_back([=, &fn] { fn(begin, end, t); });
    }
    for (auto& th : pool) th.join();
}

// Distinct voxel indices in increasing order, chosen with a seeded engine
// (Floyd's algorithm), or all voxels when `wanted` >= `total`.
std::vector<std::size_t> chooseVoxels(std::size_t total, std::size_t wanted, std::uint64_t seed) {
    std::vector<std::size_t> chosen;
    if (wanted >= total) {
        chosen.resize(total);
        for (std::size_t i = 0; i < total; ++i) chosen[i] = i;
        return chosen;
    }
    std::mt19937_64 engine(seed);
    std::unordered_set<std::size_t> set;
    set.reserve(wanted * 2);
    for (std::size_t j = total - wanted; j < total; ++j) {
        const std::size_t t = std::uniform_int_distribution<std::size_t>(0, j)(engine);
        if (!set.insert(t).second) set.insert(j);
    }
    chosen.assign(set.begin(), set.end());
    std::sort(chosen.begin(), chosen.end());
    return chosen;
}

Error cancelledError() {
    return makeError("computeClusteredHistograms(): cancelled");
}

}  // namespace

Result<std::shared_ptr<const ClusteredHistograms>> computeClusteredHistograms(
    const Volume& volume, const LhistParameters& parameters, const LhistProgress& progress,
    const CancelToken* cancel, LhistPreprocessStats* statsOut, int threads) {
    if (Status s = parameters.validate(); !s) return s.error();
    if (volume.voxelCount() == 0) return makeError("computeClusteredHistograms(): empty volume");
    if (parameters.clusters > 65535)
        return makeError("computeClusteredHistograms(): ids are 16-bit, clusters must be < 65536");
    if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    auto isCancelled = [&] { return cancel != nullptr && cancel->cancelled(); };
    auto report = [&](double fraction, std::string_view stage) {
        if (progress) progress(std::clamp(fraction, 0.0, 0.99), stage);
    };
    LhistPreprocessStats stats;
    stats.threads = threads;
    const glm::ivec3 dims = volume.dims;
    const std::size_t voxels = volume.voxelCount();
    const int bins = parameters.bins;
    const std::size_t binCount = static_cast<std::size_t>(bins);

    // Packing (on the global histogram of the same bins as the local ones).
    auto start = Clock::now();
    report(0.0, "packing");
    const BinnedVolume binned(volume, bins);
    std::vector<double> global(binCount, 0.0);
    for (std::size_t i = 0; i < voxels; ++i) global[binned.binAt(i)] += 1.0;
    const HistogramPacking packing(global, parameters.packedBins);
    const int packed = packing.packedBins();
    const std::size_t packedCount = static_cast<std::size_t>(packed);
    const LocalHistogramKernel kernel(binned, parameters.radius, volume.spacing);
    stats.packingSeconds = secondsSince(start);
    if (isCancelled()) return cancelledError();

    // Local histograms of the training subset (both hemispheres per voxel).
    start = Clock::now();
    const std::size_t wantedVoxels = (static_cast<std::size_t>(parameters.trainingSamples) + 1) / 2;
    const std::vector<std::size_t> chosen = chooseVoxels(voxels, wantedVoxels, parameters.seed);
    std::vector<float> training(chosen.size() * 2 * packedCount, 0.0f);
    {
        runParallel(chosen.size(), threads, [&](std::size_t begin, std::size_t end, int) {
            SparseHistogram forward(bins), backward(bins);
            for (std::size_t k = begin; k < end; ++k) {
                if ((k & 255) == 0 && isCancelled()) return;
                const std::size_t i = chosen[k];
                const int x = static_cast<int>(i % static_cast<std::size_t>(dims.x));
                const int y = static_cast<int>((i / static_cast<std::size_t>(dims.x)) %
                                               static_cast<std::size_t>(dims.y));
                const int z = static_cast<int>(
                    i / (static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y)));
                kernel.compute(x, y, z, forward, backward);
                packing.pack(forward, &training[(2 * k) * packedCount]);
                packing.pack(backward, &training[(2 * k + 1) * packedCount]);
            }
        });
    }
    if (isCancelled()) return cancelledError();
    stats.trainingHistograms = chosen.size() * 2;
    stats.trainingHistogramSeconds = secondsSince(start);
    report(0.1, "local histograms");

    // Clustering.
    start = Clock::now();
    LbgOptions lbg;
    lbg.codewords = parameters.clusters;
    lbg.iterations = parameters.lbgIterations;
    lbg.threads = threads;
    lbg.cancelled = cancel != nullptr ? cancel->flag() : nullptr;
    lbg.progress = [&](double f) { report(0.1 + 0.4 * f, "clustering"); };
    // Flat regions give many equal histograms: train on each distinct one
    // once, weighted by how often it occurs (the same Lloyd iterations).
    std::vector<std::uint32_t> weights;
    {
        const std::size_t n = training.size() / packedCount;
        std::vector<std::size_t> order(n);
        for (std::size_t i = 0; i < n; ++i) order[i] = i;
        const std::size_t rowBytes = packedCount * sizeof(float);
        auto row = [&](std::size_t i) { return &training[i * packedCount]; };
        std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
            return std::memcmp(row(a), row(b), rowBytes) < 0;
        });
        std::vector<float> distinct;
        distinct.reserve(training.size());
        for (std::size_t k = 0; k < n; ++k) {
            if (k > 0 && std::memcmp(row(order[k]), row(order[k - 1]), rowBytes) == 0) {
                ++weights.back();
                continue;
            }
            distinct.insert(distinct.end(), row(order[k]), row(order[k]) + packedCount);
            weights.push_back(1);
        }
        training.swap(distinct);
    }
    stats.distinctTrainingHistograms = weights.size();
    LbgResult trained = trainLbg(training, packed, lbg, weights);
    if (trained.cancelled || isCancelled()) return cancelledError();
    stats.clusteringSeconds = secondsSince(start);
    stats.finalDistortion = trained.distortion.empty() ? 0.0 : trained.distortion.back();
    // Both copies of the training set existed while duplicates were merged.
    const std::size_t trainingBytes =
        (stats.trainingHistograms + weights.size()) * packedCount * sizeof(float) +
        weights.size() * (sizeof(std::uint32_t) + 2 * sizeof(float));
    std::vector<float>().swap(training);
    const Codebook& book = trained.codebook;
    const int clusters = book.size();
    const std::size_t clusterCount = static_cast<std::size_t>(clusters);

    // Assigning: the sweep over every voxel, in z-slabs per worker.
    start = Clock::now();
    const CodewordNeighbours neighbours(book, CodewordNeighbours::DEFAULT_LIST_LENGTH, threads);
    auto result = std::make_shared<ClusteredHistograms>();
    result->dims = dims;
    result->bins = bins;
    result->clusters = clusters;
    result->radius = parameters.radius;
    result->forwardIds.assign(voxels, 0);
    result->backwardIds.assign(voxels, 0);
    std::vector<std::vector<double>> sums(static_cast<std::size_t>(threads));
    std::vector<std::vector<std::uint64_t>> members(static_cast<std::size_t>(threads));
    {
        std::atomic<std::size_t> rowsDone{0};
        const std::size_t rows =
            static_cast<std::size_t>(dims.y) * static_cast<std::size_t>(dims.z);
        std::vector<std::thread> pool;
        const int workers = std::max(1, std::min(threads, dims.z));
        sums.resize(static_cast<std::size_t>(workers));
        members.resize(static_cast<std::size_t>(workers));
        for (int t = 0; t < workers; ++t) {
            const int z0 = dims.z * t / workers;
            const int z1 = dims.z * (t + 1) / workers;
            pool.emplace_back([&, t, z0, z1] {
                std::vector<double>& sum = sums[static_cast<std::size_t>(t)];
                std::vector<std::uint64_t>& count = members[static_cast<std::size_t>(t)];
                sum.assign(clusterCount * binCount, 0.0);
                count.assign(clusterCount, 0);
                SparseHistogram hist[2] = {SparseHistogram(bins), SparseHistogram(bins)};
                std::vector<float> packedNow(2 * packedCount), packedBefore(2 * packedCount);
                std::uint16_t* ids[2] = {result->forwardIds.data(), result->backwardIds.data()};
                for (int z = z0; z < z1; ++z)
                    for (int y = 0; y < dims.y; ++y) {
                        if (isCancelled()) return;
                        int guess[2] = {0, 0};
                        bool havePrevious = false;
                        for (int x = 0; x < dims.x; ++x) {
                            kernel.compute(x, y, z, hist[0], hist[1]);
                            const std::size_t i = binned.index(x, y, z);
                            for (int h = 0; h < 2; ++h) {
                                float* p = &packedNow[static_cast<std::size_t>(h) * packedCount];
                                packing.pack(hist[h], p);
                                // Equal to the previous voxel's (flat regions):
                                // same codeword, no search.
                                const float* q =
                                    &packedBefore[static_cast<std::size_t>(h) * packedCount];
                                int id = guess[h];
                                if (!havePrevious ||
                                    std::memcmp(p, q, packedCount * sizeof(float)) != 0)
                                    id = neighbours.nearest(p, guess[h]);
                                guess[h] = id;
                                ids[h][i] = static_cast<std::uint16_t>(id);
                                ++count[static_cast<std::size_t>(id)];
                                double* row = &sum[static_cast<std::size_t>(id) * binCount];
                                for (std::uint16_t b : hist[h].touched())
                                    row[b] += hist[h].weight(b);
                            }
                            std::swap(packedNow, packedBefore);
                            havePrevious = true;
                        }
                        ++rowsDone;
                    }
            });
        }
        while (rowsDone.load() < rows && !isCancelled()) {
            report(0.5 + 0.48 * static_cast<double>(rowsDone.load()) / static_cast<double>(rows),
                   "assigning");
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        for (auto& th : pool) th.join();
    }
    if (isCancelled()) return cancelledError();
    // Representatives: the mean unpacked histogram of each cluster's members.
    result->codebook.assign(clusterCount * binCount, 0.0f);
    for (std::size_t c = 0; c < clusterCount; ++c) {
        std::uint64_t n = 0;
        for (const auto& m : members) n += m[c];
        if (n == 0) continue;
        for (std::size_t b = 0; b < binCount; ++b) {
            double s = 0.0;
            for (const auto& w : sums) s += w[c * binCount + b];
            result->codebook[c * binCount + b] = static_cast<float>(s / static_cast<double>(n));
        }
    }
    stats.assigningSeconds = secondsSince(start);
    const std::size_t accumulatorBytes =
        sums.size() * clusterCount * binCount * sizeof(double) + sums.size() * clusterCount * 8;
    stats.peakWorkingBytes = binned.memoryBytes() + result->memoryBytes() +
                             std::max(trainingBytes, accumulatorBytes + neighbours.memoryBytes()) +
                             book.words().size() * sizeof(float);
    report(0.98, "assigning");
    if (statsOut != nullptr) *statsOut = stats;
    return std::shared_ptr<const ClusteredHistograms>(std::move(result));
}

}  // namespace obscura
