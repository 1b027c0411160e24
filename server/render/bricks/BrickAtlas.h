#pragma once
// The GPU brick pool's storage: one 3D texture of brickSize^3 slots, sized
// from a byte budget and the context's GL_MAX_3D_TEXTURE_SIZE, in the
// volume's own precision (R8 for uint8, R16 for 16-bit data: CT keeps its
// Hounsfield units). int16 bricks are stored offset by 32768 (R16 is
// unsigned). Linear filtering: each slot holds its brick's apron, so a
// sample inside a slot never reads a neighbouring slot.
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
    // At least `minSlots` slots (fails when even they do not fit the limits).
    static Result<BrickAtlas> create(ScalarType type, int brickSize, std::size_t budgetBytes,
                                     std::uint32_t minSlots);

    std::uint32_t slotCount() const {
        return static_cast<std::uint32_t>(mSlots.x * mSlots.y * mSlots.z);
    }
    glm::ivec3 slots() const { return mSlots; }
    glm::ivec3 texels() const { return mSlots * mBrickSize; }
    int brickSize() const { return mBrickSize; }
    const GlTexture& texture() const { return mTexture; }
    std::size_t memoryBytes() const { return mBytes; }
    // The texel value (in [0, 1]) of stored value v: v / 255, v / 65535 or
    // (v + 32768) / 65535.
    double texelOf(double value) const;
    // Stored value = texel * texelScale() - texelOffset().
    double texelScale() const { return mType == ScalarType::UInt8 ? 255.0 : 65535.0; }
    double texelOffset() const { return mType == ScalarType::Int16 ? 32768.0 : 0.0; }

    // Writes one brick (brickSize^3 voxels of the volume's type) into `slot`.
    void upload(std::uint32_t slot, std::span<const std::byte> brick);

  private:
    GlTexture mTexture;
    ScalarType mType = ScalarType::UInt8;
    int mBrickSize = 64;
    glm::ivec3 mSlots{0};
    std::size_t mBytes = 0;
    std::vector<std::uint16_t> mScratch;  // int16 -> offset uint16
};

}  // namespace obscura
