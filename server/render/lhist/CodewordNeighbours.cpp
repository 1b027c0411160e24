#include "render/lhist/CodewordNeighbours.h"

#include <algorithm>
#include <cmath>
#include <thread>

namespace obscura {

CodewordNeighbours::CodewordNeighbours(const Codebook& book, int listLength, int threads)
    : mBook(&book),
      mLength(std::clamp(listLength, 0, std::max(0, book.size() - 1))),
      mBuiltWords(book.words()),
      mMove(static_cast<std::size_t>(book.size()), 0.0f) {
    const int count = book.size();
    const std::size_t length = static_cast<std::size_t>(mLength);
    mNeighbours.resize(static_cast<std::size_t>(count) * length);
    if (length == 0) return;
    auto build = [&](int begin, int end) {
        std::vector<Neighbour> all;
        for (int c = begin; c < end; ++c) {
            all.clear();
            for (int o = 0; o < count; ++o) {
                if (o == c) continue;
                all.push_back({std::sqrt(book.squaredDistance(book.word(o), c)),
                               static_cast<std::uint32_t>(o)});
            }
            const auto nearer = [](const Neighbour& a, const Neighbour& b) {
                return a.distance < b.distance || (a.distance == b.distance && a.word < b.word);
            };
            std::partial_sort(all.begin(), all.begin() + static_cast<std::ptrdiff_t>(length),
                              all.end(), nearer);
            std::copy_n(all.begin(), length,
                        mNeighbours.begin() + static_cast<std::ptrdiff_t>(c * length));
        }
    };
    threads = std::clamp(threads, 1, std::max(1, count / 64));
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t)
        pool.emplace_back(build, count * t / threads, count * (t + 1) / threads);
    build(0, count / threads);
    for (auto& th : pool) th.join();
    std::vector<float> nearestOther(static_cast<std::size_t>(count));
    for (int c = 0; c < count; ++c)
        nearestOther[static_cast<std::size_t>(c)] = listOf(c)[0].distance;
    const auto middle = nearestOther.begin() + count / 2;
    std::nth_element(nearestOther.begin(), middle, nearestOther.end());
    mTypicalSpacing = *middle;
}

void CodewordNeighbours::follow(const Codebook& current) {
    mBook = &current;
    const int dimension = current.dimension();
    const float jumpLimit = JUMP_FRACTION * mTypicalSpacing;
    mLargestMove = 0.0f;
    mJumped.clear();
    for (int c = 0; c < current.size(); ++c) {
        const float move = std::sqrt(current.squaredDistance(
            mBuiltWords.data() + static_cast<std::size_t>(c) * dimension, c));
        // Rounded up a little: a bound that is too small could stop a walk early.
        const float bound = move * (1.0f + 1e-5f) + 1e-9f;
        mMove[static_cast<std::size_t>(c)] = bound;
        if (bound > jumpLimit)
            mJumped.push_back(c);
        else
            mLargestMove = std::max(mLargestMove, bound);
    }
}

int CodewordNeighbours::nearest(const float* v, int guess, float* squaredDistanceOut) const {
    const Codebook& book = *mBook;
    const int count = book.size();
    if (guess < 0 || guess >= count) guess = 0;
    int best = guess;
    float bestSquared = book.squaredDistance(v, best);
    // Codewords that jumped are compared directly, so that the walks'
    // slack only has to cover the small moves of all the others.
    for (int c : mJumped) {
        const float d = book.squaredDistance(v, c);
        if (d < bestSquared || (d == bestSquared && c < best)) {
            best = c;
            bestSquared = d;
        }
    }
    // Walk the best codeword's neighbours outwards; restart from a new best.
    for (bool improved = true; improved;) {
        improved = false;
        // Beyond this listed distance no codeword that did not jump can be
        // within 2 x the best distance of the best codeword now, after the
        // moves. The relative
        // margin covers float rounding (~dimension x 2^-24), so codewords
        // that could tie or win in float arithmetic stay inside.
        const float reach = 2.0f * std::sqrt(bestSquared) * (1.0f + 1e-4f) + 1e-9f +
                            mMove[static_cast<std::size_t>(best)] + mLargestMove;
        const Neighbour* list = listOf(best);
        int k = 0;
        for (; k < mLength && list[k].distance <= reach; ++k) {
            const int c = static_cast<int>(list[k].word);
            const float d = book.squaredDistance(v, c);
            if (d < bestSquared || (d == bestSquared && c < best)) {
                best = c;
                bestSquared = d;
                improved = true;
                break;
            }
        }
        // The list ended before its distances passed the reach: codewords
        // beyond it may still be nearer, so scan them all.
        if (!improved && k == mLength && mLength < count - 1)
            return book.nearest(v, best, squaredDistanceOut);
    }
    if (squaredDistanceOut != nullptr) *squaredDistanceOut = bestSquared;
    return best;
}

}  // namespace obscura
