#pragma once
// Exact nearest-codeword search that starts from a good guess (Orchard
// 1991): with each codeword's other codewords sorted by distance, a search
// holding the best codeword b at distance d from the query only needs the
// codewords within 2d of b, since by the triangle inequality any c with
// |b - c| > 2d is farther from the query than b. The lhist assignment sweep
// (LhistPreprocess) seeds every voxel's search with its x-neighbour's
// codeword, whose histograms are nearly the same, so d is small and the walk
// short; Codebook::nearest scans every codeword.
#include <cstdint>
#include <vector>

#include "render/lhist/VectorQuantiser.h"

namespace obscura {

class CodewordNeighbours {
  public:
    // Measured on the bucky and MRI-head training sets at nc 2048: 32 and
    // 128 fall back to the full scan often, 1024 costs more to sort than it
    // saves; 512 is 8 MiB at nc 2048.
    static constexpr int DEFAULT_LIST_LENGTH = 512;

    // Keeps, per codeword, the `listLength` nearest others (memory
    // size x listLength x 8 bytes); a search that walks off the end of a
    // list finishes with Codebook::nearest, so the answer stays exact.
    // `book` must outlive the searches (or be replaced with follow()).
    CodewordNeighbours(const Codebook& book, int listLength, int threads);

    // Searches `current` from now on: the same number of codewords, moved
    // since the lists were built (a Lloyd pass). The lists are kept, their
    // distances loosened by the moves (|b'c'| >= |bc| - move(b) - move(c)),
    // so searches stay exact but walk further as the moves add up. Codewords
    // that moved more than JUMP_FRACTION of the typical spacing (LBG moves
    // an emptied codeword across the codebook) are compared directly in
    // every search instead of loosening every walk.
    void follow(const Codebook& current);
    static constexpr float JUMP_FRACTION = 0.25f;
    // The largest move of a codeword that did not jump (at most
    // JUMP_FRACTION x typicalSpacing()), how many jumped, and the median
    // distance from a codeword to its nearest other when the lists were
    // built.
    float largestMove() const { return mLargestMove; }
    std::size_t jumpedCount() const { return mJumped.size(); }
    float typicalSpacing() const { return mTypicalSpacing; }
    int size() const { return static_cast<int>(mMove.size()); }

    // The same answer as book.nearest(v, guess, squaredDistance): the
    // exhaustive minimum, ties to the lower index.
    int nearest(const float* v, int guess, float* squaredDistance = nullptr) const;

    std::size_t memoryBytes() const {
        return mNeighbours.size() * sizeof(Neighbour) +
               (mBuiltWords.size() + mMove.size()) * sizeof(float);
    }

  private:
    struct Neighbour {
        float distance;  // Euclidean (not squared), when the lists were built
        std::uint32_t word;
    };
    const Neighbour* listOf(int c) const {
        return mNeighbours.data() + static_cast<std::size_t>(c) * static_cast<std::size_t>(mLength);
    }

    const Codebook* mBook;
    int mLength = 0;
    std::vector<Neighbour> mNeighbours;
    std::vector<float> mBuiltWords;  // the codewords the lists were built from
    std::vector<float> mMove;        // per codeword, how far it moved since
    std::vector<int> mJumped;        // moved more than JUMP_FRACTION x spacing
    float mLargestMove = 0.0f;
    float mTypicalSpacing = 0.0f;
};

}  // namespace obscura
