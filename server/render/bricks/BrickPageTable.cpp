#include "render/bricks/BrickPageTable.h"

#include "bricked_page.glsl"
#include "obscura/gpu/GlAllocation.h"
#include "render/bricks/BrickAddress.h"

namespace obscura {

Result<BrickPageTable> BrickPageTable::create(const PyramidGeometry& geometry) {
    if (geometry.levels.empty() ||
        geometry.levels.size() > static_cast<std::size_t>(BRICK_MAX_LEVELS))
        return makeError("BrickPageTable::create(): " + std::to_string(geometry.levels.size()) +
                         " levels (1.." + std::to_string(BRICK_MAX_LEVELS) + ")");
    BrickPageTable table;
    const glm::ivec3 bricks0 = geometry.levels.front().bricks;
    int depth = 0;
    for (const PyramidLevel& level : geometry.levels) {
        table.mPageZ.push_back(depth);
        depth += level.bricks.z;
    }
    table.mSize = glm::ivec3(bricks0.x, bricks0.y, depth);
    auto texture = allocateTexture3D(GL_R32UI, table.mSize, 1, "BrickPageTable::create()");
    if (!texture) return texture.error();
    table.mTexture = std::move(*texture);
    table.mEntries.assign(static_cast<std::size_t>(table.mSize.x) * table.mSize.y * table.mSize.z,
                          BRICK_PAGE_MISSING);
    const std::uint64_t count = geometry.brickCount();
    table.mOffsets.resize(count);
    for (std::uint64_t i = 0; i < count; ++i) {
        const BrickAddress a = brickAddress(geometry, i);
        const glm::ivec3 t =
            a.brick + glm::ivec3(0, 0, table.mPageZ[static_cast<std::size_t>(a.level)]);
        table.mOffsets[i] = static_cast<std::uint32_t>(
            (static_cast<std::size_t>(t.z) * table.mSize.y + t.y) * table.mSize.x + t.x);
    }
    const GLuint id = table.mTexture.id();
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return table;
}

void BrickPageTable::set(std::uint64_t brick, std::uint32_t entry) {
    std::uint32_t& e = mEntries[offsetOf(brick)];
    if (e != entry) mDirty = true;
    e = entry;
}

void BrickPageTable::flush() {
    if (!mDirty) return;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage3D(mTexture.id(), 0, 0, 0, 0, mSize.x, mSize.y, mSize.z, GL_RED_INTEGER,
                        GL_UNSIGNED_INT, mEntries.data());
    mDirty = false;
}

}  // namespace obscura
