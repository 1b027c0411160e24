// CodewordNeighbours (Orchard's search from a guess) must give exactly the
// exhaustive nearest codeword, ties to the lower index, whatever the guess
// and however short the neighbour lists (a walk off a list's end falls back
// to the full scan).
#include <gtest/gtest.h>

#include <random>

#include "render/lhist/CodewordNeighbours.h"
#include "render/lhist/VectorQuantiser.h"

namespace obscura {
namespace {

// Exhaustive minimum in the codebook's own summation order, lower index on ties.
int exhaustiveNearest(const Codebook& book, const float* v, float* distance) {
    int best = 0;
    float bestD = book.squaredDistance(v, 0);
    for (int c = 1; c < book.size(); ++c) {
        const float d = book.squaredDistance(v, c);
        if (d < bestD) {
            bestD = d;
            best = c;
        }
    }
    *distance = bestD;
    return best;
}

std::vector<float> gaussianClusters(int count, int dimension, std::uint64_t seed) {
    std::mt19937_64 engine(seed);
    std::normal_distribution<float> noise(0.0f, 0.08f);
    std::vector<float> v(static_cast<std::size_t>(count * dimension));
    for (int i = 0; i < count; ++i)
        for (int d = 0; d < dimension; ++d)
            v[static_cast<std::size_t>(i * dimension + d)] =
                static_cast<float>((i % 5) == d % 5 ? 1.0 : 0.0) + noise(engine);
    return v;
}

TEST(CodewordNeighbours, NearestIsTheExhaustiveMinimumForAnyGuessAndListLength) {
    const int dim = 16;
    const int words = 300;
    const Codebook book(dim, gaussianClusters(words, dim, 3));
    const std::vector<float> queries = gaussianClusters(400, dim, 4);
    for (int length : {1, 8, 64, words - 1, 10000}) {
        const CodewordNeighbours neighbours(book, length, 2);
        for (int q = 0; q < 400; ++q) {
            const float* v = &queries[static_cast<std::size_t>(q * dim)];
            float expectedD = 0.0f;
            const int expected = exhaustiveNearest(book, v, &expectedD);
            for (int guess : {0, words - 1, (q * 37) % words, expected, -5, words + 3}) {
                float d = -1.0f;
                ASSERT_EQ(neighbours.nearest(v, guess, &d), expected)
                    << "list length " << length << ", query " << q << ", guess " << guess;
                EXPECT_EQ(d, expectedD);
            }
        }
    }
}

TEST(CodewordNeighbours, TiesAndDuplicateCodewordsGoToTheLowerIndex) {
    // Integer coordinates: every distance below is exact in float.
    const int dim = 4;
    const std::vector<float> words = {
        2, 0, 0, 0,  // 0
        0, 0, 0, 0,  // 1
        4, 0, 0, 0,  // 2
        0, 0, 0, 0,  // 3: duplicate of 1
        9, 9, 9, 9,  // 4
    };
    const Codebook book(dim, words);
    for (int length : {1, 2, 4}) {
        const CodewordNeighbours neighbours(book, length, 1);
        // (1,0,0,0) is 1 from words 0, 1 and 3: the lowest index wins.
        const float midway[4] = {1, 0, 0, 0};
        // (3,0,0,0) is 1 from words 0 and 2.
        const float other[4] = {3, 0, 0, 0};
        // (0,0,0,0) is 0 from 1 and its duplicate 3.
        const float duplicate[4] = {0, 0, 0, 0};
        for (int guess = 0; guess < 5; ++guess) {
            float d = -1.0f;
            EXPECT_EQ(neighbours.nearest(midway, guess, &d), 0) << length << " " << guess;
            EXPECT_EQ(d, 1.0f);
            EXPECT_EQ(neighbours.nearest(other, guess, &d), 0) << length << " " << guess;
            EXPECT_EQ(neighbours.nearest(duplicate, guess, &d), 1) << length << " " << guess;
            EXPECT_EQ(d, 0.0f);
            EXPECT_EQ(book.nearest(duplicate, guess), 1);
        }
    }
}

TEST(CodewordNeighbours, ListsAreCappedByTheCodebookAndOneWordIsTrivial) {
    const Codebook one(3, {0.5f, 0.5f, 0.5f});
    const CodewordNeighbours neighbours(one, 512, 2);
    EXPECT_EQ(neighbours.memoryBytes(), 0u);
    const float v[3] = {7, 8, 9};
    float d = 0.0f;
    EXPECT_EQ(neighbours.nearest(v, 0, &d), 0);
    EXPECT_FLOAT_EQ(d, 6.5f * 6.5f + 7.5f * 7.5f + 8.5f * 8.5f);
    const Codebook three(1, {0.0f, 1.0f, 5.0f});
    EXPECT_EQ(CodewordNeighbours(three, 512, 1).memoryBytes(), 3u * 2u * 8u);
}

}  // namespace
}  // namespace obscura
