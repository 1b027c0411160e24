#pragma once
// The GPU brick pool's storage: one 3D texture of brickSize^3 slots, in the
// volume's own precision (R8 for uint8, R16 for 16-bit data: CT keeps its
// Hounsfield units). int16 bricks are stored offset by 32768 (R16 is
// unsigned). Linear filtering: each slot holds its brick's apron, so a
// sample inside a slot never reads a neighbouring slot.
//
// Its capacity follows from a byte budget and GL_MAX_3D_TEXTURE_SIZE, but
// only the slots asked for first are allocated (a software rasteriser
// zero-fills a texture in host memory when it is allocated: a 1 GiB atlas
// cost llvmpipe seconds before the first frame). It grows on demand along
// its slowest axis (z) only, so every existing slot keeps its index and its
// texel position and is copied into the larger texture as it is.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

class BrickAtlas {
  public:
    // Room for at least `minSlots` slots (fails when even they do not fit
    // the limits) and at most what `budgetBytes` holds; allocated now: at
    // least `minSlots` and `initialBytes`, in whole layers of slots.
    static Result<BrickAtlas> create(ScalarType type, int brickSize, std::size_t budgetBytes,
                                     std::size_t initialBytes, std::uint32_t minSlots);

    // Slots allocated now.
    std::uint32_t slotCount() const {
        return static_cast<std::uint32_t>(mSlots.x * mSlots.y * mSlots.z);
    }
    // The most slots it may grow to.
    std::uint32_t capacity() const {
        return static_cast<std::uint32_t>(mSlots.x * mSlots.y * mMaxLayers);
    }
    // At least `slots` slots allocated (up to the capacity): the layers are
    // doubled (or more, as `slots` needs) and the old slots copied. A failed
    // allocation keeps the atlas as it was and makes its size the capacity.
    Status grow(std::uint32_t slots);

    glm::ivec3 slots() const { return mSlots; }
    // Where slot `slot` lies, in slots along each axis (x fastest).
    glm::uvec3 slotCoordinates(std::uint32_t slot) const;
    glm::ivec3 texels() const { return mSlots * mBrickSize; }
    int brickSize() const { return mBrickSize; }
    const GlTexture& texture() const { return mTexture; }
    // The bytes allocated now (what the GPU holds), not the capacity.
    std::size_t memoryBytes() const { return mSlotBytes * slotCount(); }
    // The texel value (in [0, 1]) of stored value v: v / 255, v / 65535 or
    // (v + 32768) / 65535.
    double texelOf(double value) const;
    // Stored value = texel * texelScale() - texelOffset().
    double texelScale() const { return mType == ScalarType::UInt8 ? 255.0 : 65535.0; }
    double texelOffset() const { return mType == ScalarType::Int16 ? 32768.0 : 0.0; }

    // Writes one brick (brickSize^3 voxels of the volume's type) into `slot`.
    void upload(std::uint32_t slot, std::span<const std::byte> brick);

  private:
    Result<GlTexture> allocate(int layers) const;

    GlTexture mTexture;
    ScalarType mType = ScalarType::UInt8;
    int mBrickSize = 64;
    glm::ivec3 mSlots{0};  // allocated; x and y never change
    int mMaxLayers = 0;    // the most slots along z
    std::size_t mSlotBytes = 0;
    std::vector<std::uint16_t> mScratch;  // int16 -> offset uint16
};

}  // namespace obscura
