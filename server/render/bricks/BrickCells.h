#pragma once
// Empty space inside the resident bricks of a pool (docs/large-volumes.md,
// "Empty space inside bricks"): each brick's interior is cut into
// BRICK_CELLS^3 cells (bricked_page.glsl). When a brick is uploaded, the
// min and max of every cell are taken from its voxels, over the voxels the
// trilinear samples inside the cell read (the brick's apron included), and
// kept per atlas slot; they are classified under the TF then, and all of
// them again when the TF changes, as the unbricked occupancy grid is.
// One bit per cell per brick of the pyramid (set: empty) in a buffer the
// march reads; a brick that is not resident has no bits set (its samples
// come from a coarser level, whose bricks are not cut).
#include <cstdint>
#include <span>
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "render/bricks/TfVisibility.h"

namespace obscura {

class BrickCells {
  public:
    static Result<BrickCells> create(std::uint64_t brickCount, std::uint32_t slots, ScalarType type,
                                     int brickSize, int apron);

    // `slot` now holds `brick`, whose stored voxels are `data`.
    void upload(std::uint32_t slot, std::uint64_t brick, std::span<const std::byte> data,
                const TfVisibility& tf);
    // The brick in `slot` leaves it: its bits are cleared.
    void evict(std::uint32_t slot);
    void growSlots(std::uint32_t slots);
    // Every resident brick's cells under a new TF.
    void classify(const TfVisibility& tf);
    // The bits changed since the last flush, to the GPU.
    void flush();
    void bind() const;
    void unbind() const;

    // Words of `brick`'s bits (tests).
    std::span<const std::uint32_t> bitsOf(std::uint64_t brick) const;
    std::size_t memoryBytes() const { return mBits.size() * sizeof(std::uint32_t); }

  private:
    void classifySlot(std::uint32_t slot, const TfVisibility& tf);
    void markDirty(std::uint64_t brick);

    static constexpr std::uint64_t NO_BRICK = ~std::uint64_t{0};
    GlBuffer mBuffer;
    ScalarType mType = ScalarType::UInt8;
    int mBrickSize = 64;
    int mApron = 1;
    std::vector<std::uint32_t> mBits;  // per brick of the pyramid
    // Per slot allocated: min, max of each cell (4 KB a slot, 1/128 of a
    // 16-bit slot's GPU bytes; it grows with the atlas).
    std::vector<float> mMinMax;
    std::vector<std::uint64_t> mBrickOf;        // per slot
    std::size_t mDirtyBegin = ~std::size_t{0};  // words changed: [begin, end)
    std::size_t mDirtyEnd = 0;
};

}  // namespace obscura
