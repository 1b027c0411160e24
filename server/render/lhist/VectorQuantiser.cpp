#include "render/lhist/VectorQuantiser.h"

#include "render/lhist/CodewordNeighbours.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <optional>
#include <thread>

namespace obscura {

Codebook::Codebook(int dimension, std::vector<float> words)
    : mDimension(dimension), mWords(std::move(words)) {}

namespace {

// Squared distance, 4 dimensions at a time, stopping early once the sum
// exceeds `limit`. Without an early stop the result does not depend on
// `limit`: every caller sums in this one order.
inline float partialSquaredDistance(const float* v, const float* w, int dimension, float limit) {
    float d = 0.0f;
    int i = 0;
    for (; i + 4 <= dimension && d <= limit; i += 4)
        d += (v[i] - w[i]) * (v[i] - w[i]) + (v[i + 1] - w[i + 1]) * (v[i + 1] - w[i + 1]) +
             (v[i + 2] - w[i + 2]) * (v[i + 2] - w[i + 2]) +
             (v[i + 3] - w[i + 3]) * (v[i + 3] - w[i + 3]);
    if (d > limit) return d;
    for (; i < dimension; ++i) d += (v[i] - w[i]) * (v[i] - w[i]);
    return d;
}

}  // namespace

float Codebook::squaredDistance(const float* v, int c) const {
    return partialSquaredDistance(v, word(c), mDimension, std::numeric_limits<float>::infinity());
}

int Codebook::nearest(const float* v, int guess, float* squaredDistanceOut) const {
    const int count = size();
    if (guess < 0 || guess >= count) guess = 0;
    int best = guess;
    float bestDistance = squaredDistance(v, guess);
    for (int c = 0; c < count; ++c) {
        if (c == guess) continue;
        // Partial distance: give up on c as soon as it is farther than the best.
        const float d = partialSquaredDistance(v, word(c), mDimension, bestDistance);
        if (d < bestDistance || (d == bestDistance && c < best)) {
            best = c;
            bestDistance = d;
        }
    }
    if (squaredDistanceOut != nullptr) *squaredDistanceOut = bestDistance;
    return best;
}

namespace {

// Each search compares the jumped codewords directly: a few dozen cost less
// than rebuilding the lists.
constexpr std::size_t MAX_JUMPED = 32;

template <typename Fn>
void parallelFor(std::size_t count, int threads, Fn fn) {
    threads = std::max(1, std::min<int>(threads, static_cast<int>(count / 256) + 1));
    if (threads == 1) {
        fn(std::size_t{0}, count, 0);
        return;
    }
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) {
        const std::size_t begin = count * t / threads;
        const std::size_t end = count * (t + 1) / threads;
        pool.emplace_back([=] { fn(begin, end, t); });
    }
    for (auto& th : pool) th.join();
}

}  // namespace

LbgResult trainLbg(const std::vector<float>& training, int dimension, const LbgOptions& options,
                   const std::vector<std::uint32_t>& weights) {
    LbgResult result;
    const std::size_t count =
        dimension > 0 ? training.size() / static_cast<std::size_t>(dimension) : 0;
    auto weightOf = [&](std::size_t i) {
        return weights.empty() ? 1.0 : static_cast<double>(weights[i]);
    };
    double totalWeight = 0.0;
    for (std::size_t i = 0; i < count; ++i) totalWeight += weightOf(i);
    const int target = std::max(1, options.codewords);
    const std::size_t dim = static_cast<std::size_t>(dimension);
    std::vector<float> words(dim, 0.0f);
    {
        std::vector<double> mean(dim, 0.0);
        for (std::size_t i = 0; i < count; ++i)
            for (std::size_t d = 0; d < dim; ++d) mean[d] += weightOf(i) * training[i * dim + d];
        for (std::size_t d = 0; d < dim; ++d)
            words[d] = totalWeight > 0.0 ? static_cast<float>(mean[d] / totalWeight) : 0.0f;
    }
    std::vector<int> assignment(count, 0);
    std::vector<float> distance(count, 0.0f);
    int size = 1;
    // Rough total of passes, for progress.
    int levels = 0;
    for (int s = 1; s < target; s *= 2) ++levels;
    const double totalPasses = std::max(1, (levels + 1) * options.iterations);
    int passesDone = 0;

    auto clusterDistortion = [&](int k) {
        std::vector<double> sum(static_cast<std::size_t>(k), 0.0);
        for (std::size_t i = 0; i < count; ++i)
            sum[static_cast<std::size_t>(assignment[i])] += weightOf(i) * distance[i];
        return sum;
    };

    std::optional<CodewordNeighbours> neighbours;
    bool first = true;
    while (true) {
        if (!first) {
            // Split the codewords with the largest distortion (all of them
            // while doubling still fits under the target).
            const int splits = std::min(size, target - size);
            const std::vector<double> perCluster = clusterDistortion(size);
            std::vector<int> order(static_cast<std::size_t>(size));
            std::iota(order.begin(), order.end(), 0);
            std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
                return perCluster[static_cast<std::size_t>(a)] >
                       perCluster[static_cast<std::size_t>(b)];
            });
            words.resize(static_cast<std::size_t>(size + splits) * dim);
            for (int j = 0; j < splits; ++j) {
                const std::size_t c = static_cast<std::size_t>(order[static_cast<std::size_t>(j)]);
                float* a = words.data() + c * dim;
                float* b = words.data() + static_cast<std::size_t>(size + j) * dim;
                for (std::size_t d = 0; d < dim; ++d) {
                    // Relative perturbation, plus a tiny absolute one so
                    // that empty bins can separate too.
                    const float delta =
                        0.01f * a[d] + 1e-6f * static_cast<float>((d % 2) * 2) - 1e-6f;
                    b[d] = a[d] - delta;
                    a[d] = a[d] + delta;
                }
            }
            size += splits;
        }
        first = false;
        double previous = -1.0;
        for (int pass = 0; pass < options.iterations; ++pass) {
            if (options.cancelled != nullptr && options.cancelled->load()) {
                result.cancelled = true;
                result.codebook = Codebook(dimension, words);
                return result;
            }
            const Codebook book(dimension, words);
            // Every vector's search starts from its codeword of the last
            // pass, usually still the nearest, which the neighbour lists
            // confirm without scanning the codebook. Building the lists costs
            // about 10x a pass's searches, so the passes of one codebook size
            // keep them until more than MAX_JUMPED codewords have jumped.
            if (neighbours && neighbours->size() == size) neighbours->follow(book);
            if (!neighbours || neighbours->size() != size || neighbours->jumpedCount() > MAX_JUMPED)
                neighbours.emplace(book, CodewordNeighbours::DEFAULT_LIST_LENGTH, options.threads);
            parallelFor(count, options.threads, [&](std::size_t begin, std::size_t end, int) {
                for (std::size_t i = begin; i < end; ++i)
                    assignment[i] =
                        neighbours->nearest(&training[i * dim], assignment[i], &distance[i]);
            });
            double total = 0.0;
            for (std::size_t i = 0; i < count; ++i) total += weightOf(i) * distance[i];
            const double distortion = totalWeight > 0.0 ? total / totalWeight : 0.0;
            result.distortion.push_back(distortion);
            result.codebookSizeAtPass.push_back(size);
            ++passesDone;
            if (options.progress) options.progress(std::min(1.0, passesDone / totalPasses));
            // Converged: the codewords would barely move.
            if (previous >= 0.0 && previous - distortion <= 1e-4 * previous) break;
            previous = distortion;
            // Move every codeword to its members' mean (double sums).
            std::vector<double> sums(static_cast<std::size_t>(size) * dim, 0.0);
            std::vector<double> members(static_cast<std::size_t>(size), 0.0);
            for (std::size_t i = 0; i < count; ++i) {
                const std::size_t c = static_cast<std::size_t>(assignment[i]);
                const double w = weightOf(i);
                members[c] += w;
                for (std::size_t d = 0; d < dim; ++d)
                    sums[c * dim + d] += w * training[i * dim + d];
            }
            std::vector<std::size_t> byDistance;
            std::size_t nextFar = 0;
            for (int c = 0; c < size; ++c) {
                const std::size_t cc = static_cast<std::size_t>(c);
                float* w = words.data() + cc * dim;
                if (members[cc] > 0.0) {
                    for (std::size_t d = 0; d < dim; ++d)
                        w[d] = static_cast<float>(sums[cc * dim + d] / members[cc]);
                    continue;
                }
                // Empty: take the worst-served training vector left.
                if (byDistance.empty()) {
                    byDistance.resize(count);
                    std::iota(byDistance.begin(), byDistance.end(), std::size_t{0});
                    std::stable_sort(
                        byDistance.begin(), byDistance.end(),
                        [&](std::size_t a, std::size_t b) { return distance[a] > distance[b]; });
                }
                if (nextFar < byDistance.size() && distance[byDistance[nextFar]] > 0.0f) {
                    const std::size_t i = byDistance[nextFar++];
                    std::copy_n(&training[i * dim], dim, w);
                }
            }
        }
        if (size >= target) break;
    }
    result.codebook = Codebook(dimension, std::move(words));
    return result;
}

}  // namespace obscura
