#include "render/bricks/BrickAtlas.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bricked_page.glsl"
#include "obscura/gpu/GlAllocation.h"
#include "obscura/util/Check.h"

namespace obscura {

namespace {

// Slots per axis for `wanted` slots, each axis at most `maxPerAxis`: fill
// z, then y, then x (at most maxPerAxis^2 - 1 of the wanted slots are lost
// to the layout, none while wanted <= maxPerAxis). Texels are stored x
// fastest, so a narrow atlas keeps each slot's slices close in memory: a
// brick then spans no more address space than a slab of the volume's own
// texture would.
glm::ivec3 slotGrid(std::uint64_t wanted, int maxPerAxis) {
    const auto cap = static_cast<std::uint64_t>(maxPerAxis);
    const std::uint64_t z = std::clamp<std::uint64_t>(wanted, 1, cap);
    const std::uint64_t y = std::clamp<std::uint64_t>(wanted / z, 1, cap);
    const std::uint64_t x = std::clamp<std::uint64_t>(wanted / (z * y), 1, cap);
    return {static_cast<int>(x), static_cast<int>(y), static_cast<int>(z)};
}

}  // namespace

Result<BrickAtlas> BrickAtlas::create(ScalarType type, int brickSize, std::size_t budgetBytes,
                                      std::size_t initialBytes, std::uint32_t minSlots) {
    if (type != ScalarType::UInt8 && type != ScalarType::UInt16 && type != ScalarType::Int16)
        return makeError("BrickAtlas::create(): bricks are uint8, uint16 or int16");
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    // At most 256 slots per axis: a page-table entry holds 8 bits of each
    // slot coordinate (bricked_page.glsl).
    const int maxPerAxis = std::clamp(maxSize / brickSize, 1, 1 << BRICK_PAGE_SLOT_BITS);
    const std::size_t slotBytes = static_cast<std::size_t>(brickSize) * brickSize * brickSize *
                                  (type == ScalarType::UInt8 ? 1 : 2);
    const std::uint64_t wanted = std::max<std::uint64_t>(budgetBytes / slotBytes, minSlots);
    BrickAtlas atlas;
    atlas.mType = type;
    atlas.mBrickSize = brickSize;
    atlas.mSlotBytes = slotBytes;
    const glm::ivec3 full = slotGrid(wanted, maxPerAxis);
    atlas.mSlots = full;
    atlas.mMaxLayers = full.z;
    if (atlas.capacity() < minSlots)
        return makeError("BrickAtlas::create(): " + std::to_string(minSlots) +
                         " slots exceed GL_MAX_3D_TEXTURE_SIZE " + std::to_string(maxSize));
    const std::uint64_t layer = static_cast<std::uint64_t>(full.x) * full.y;
    const std::uint64_t first = std::max<std::uint64_t>(initialBytes / slotBytes, minSlots);
    atlas.mSlots.z = static_cast<int>(std::clamp<std::uint64_t>(
        (first + layer - 1) / layer, 1, static_cast<std::uint64_t>(full.z)));
    auto texture = atlas.allocate(atlas.mSlots.z);
    if (!texture) return texture.error();
    atlas.mTexture = std::move(*texture);
    return atlas;
}

Result<GlTexture> BrickAtlas::allocate(int layers) const {
    const glm::ivec3 texels = glm::ivec3(mSlots.x, mSlots.y, layers) * mBrickSize;
    auto texture = allocateTexture3D(mType == ScalarType::UInt8 ? GL_R8 : GL_R16, texels, 1,
                                     "BrickAtlas::create()");
    if (!texture) return texture.error();
    setTrilinearClampToEdge(*texture);
    return texture;
}

Status BrickAtlas::grow(std::uint32_t slots) {
    if (slots <= slotCount()) return {};
    if (slotCount() >= capacity())
        return makeError("BrickAtlas::grow(): at its capacity of " + std::to_string(capacity()) +
                         " slots");
    const int layer = mSlots.x * mSlots.y;
    const int needed = static_cast<int>((std::min(slots, capacity()) + layer - 1) / layer);
    const int layers = std::min(mMaxLayers, std::max(2 * mSlots.z, needed));
    auto texture = allocate(layers);
    if (!texture) {
        mMaxLayers = mSlots.z;  // the GPU has no room: grow no more
        return texture.error();
    }
    const glm::ivec3 t = texels();
    glCopyImageSubData(mTexture.id(), GL_TEXTURE_3D, 0, 0, 0, 0, texture->id(), GL_TEXTURE_3D, 0, 0,
                       0, 0, t.x, t.y, t.z);
    mTexture = std::move(*texture);
    mSlots.z = layers;
    return {};
}

glm::uvec3 BrickAtlas::slotCoordinates(std::uint32_t slot) const {
    const auto x = static_cast<std::uint32_t>(mSlots.x), y = static_cast<std::uint32_t>(mSlots.y);
    return {slot % x, (slot / x) % y, slot / (x * y)};
}

double BrickAtlas::texelOf(double value) const {
    return (value + texelOffset()) / texelScale();
}

void BrickAtlas::upload(std::uint32_t slot, std::span<const std::byte> brick) {
    OBSCURA_CHECK_LT(slot, slotCount());
    const std::size_t voxels = static_cast<std::size_t>(mBrickSize) * mBrickSize * mBrickSize;
    const std::size_t bpv = mType == ScalarType::UInt8 ? 1 : 2;
    OBSCURA_CHECK_EQ(brick.size(), voxels * bpv);
    const glm::ivec3 at = glm::ivec3(slotCoordinates(slot)) * mBrickSize;
    const void* data = brick.data();
    if (mType == ScalarType::Int16) {
        mScratch.resize(voxels);
        for (std::size_t i = 0; i < voxels; ++i) {
            std::int16_t v;
            std::memcpy(&v, brick.data() + 2 * i, 2);
            mScratch[i] = static_cast<std::uint16_t>(static_cast<int>(v) + 32768);
        }
        data = mScratch.data();
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage3D(mTexture.id(), 0, at.x, at.y, at.z, mBrickSize, mBrickSize, mBrickSize,
                        GL_RED, mType == ScalarType::UInt8 ? GL_UNSIGNED_BYTE : GL_UNSIGNED_SHORT,
                        data);
}

}  // namespace obscura
