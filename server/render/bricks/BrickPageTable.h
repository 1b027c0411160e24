#pragma once
// The page table of a bricked volume: one uint per brick of every level
// (bricked_page.glsl gives the encoding), as an R32UI 3D texture in which
// the levels are stacked along z (level l's bricks start at slice
// levelPageZ(l)), so one sampler serves every level. Edited on a CPU mirror;
// flush() uploads it when anything changed (a few hundred KiB at most).
#include <cstdint>
#include <vector>

#include "obscura/bricks/PyramidFormat.h"
#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"

namespace obscura {

class BrickPageTable {
  public:
    static Result<BrickPageTable> create(const PyramidGeometry& geometry);

    void set(std::uint64_t brick, std::uint32_t entry);
    std::uint32_t get(std::uint64_t brick) const { return mEntries[offsetOf(brick)]; }
    void flush();

    int levelPageZ(int level) const { return mPageZ[static_cast<std::size_t>(level)]; }
    const GlTexture& texture() const { return mTexture; }
    std::size_t memoryBytes() const { return mEntries.size() * sizeof(std::uint32_t); }

  private:
    std::size_t offsetOf(std::uint64_t brick) const { return mOffsets[brick]; }

    GlTexture mTexture;
    glm::ivec3 mSize{0};
    std::vector<int> mPageZ;
    std::vector<std::uint32_t> mEntries;  // the texture's texels, x fastest
    std::vector<std::uint32_t> mOffsets;  // brick index -> texel
    bool mDirty = true;
};

}  // namespace obscura
