#pragma once
// What the rays of a frame report about bricks (bricked_volume.glsl): one
// bit per brick of the pyramid for "wanted at the frame's level but not
// resident", one for "resident and sampled". Cleared before each frame and
// read back after it. The GPU's bits are untrusted sizes: at most
// `maxMissing` missing bricks are returned, and bits beyond the pyramid's
// brick count are ignored.
#include <cstdint>
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"

namespace obscura {

struct BrickFeedbackReport {
    std::vector<std::uint64_t> missing;  // brick indices, ascending, at most maxMissing
    std::uint64_t missingTotal = 0;      // all missing bits set
    std::vector<std::uint64_t> used;     // brick indices, ascending
};

class BrickFeedback {
  public:
    static Result<BrickFeedback> create(std::uint64_t brickCount);

    void clear();
    void bind() const;
    void unbind() const;
    BrickFeedbackReport read(std::size_t maxMissing);

    std::uint32_t words() const { return mWords; }
    std::size_t memoryBytes() const { return std::size_t{2} * mWords * sizeof(std::uint32_t); }

  private:
    GlBuffer mBuffer;
    std::uint64_t mBrickCount = 0;
    std::uint32_t mWords = 0;
    std::vector<std::uint32_t> mBits;
};

}  // namespace obscura
