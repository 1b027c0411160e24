#include "obscura/render/BrickedVolume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

namespace obscura {

BrickedVolume::BrickedVolume(std::shared_ptr<const PyramidFile> file, std::size_t cpuCacheBytes)
    : mFile(std::move(file)), mCache(std::make_unique<BrickCache>(mFile, cpuCacheBytes)) {
    const PyramidLevel& level0 = geometry().levels.front();
    const std::uint64_t count = static_cast<std::uint64_t>(level0.bricks.x) *
                                static_cast<std::uint64_t>(level0.bricks.y) *
                                static_cast<std::uint64_t>(level0.bricks.z);
    mRange = {static_cast<double>(mFile->record(0).min), static_cast<double>(mFile->record(0).max)};
    for (std::uint64_t i = 1; i < count; ++i) {
        mRange.min = std::min(mRange.min, static_cast<double>(mFile->record(i).min));
        mRange.max = std::max(mRange.max, static_cast<double>(mFile->record(i).max));
    }
}

glm::dvec3 BrickedVolume::levelSpacing(int level) const {
    return spacing() * std::ldexp(1.0, level);
}

int BrickedVolume::proxyLevel(int maxEdge, std::size_t maxBytes) const {
    for (int l = 0; l < levelCount(); ++l) {
        const glm::ivec3 d = geometry().levels[static_cast<std::size_t>(l)].dims;
        const std::size_t bytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                                  static_cast<std::size_t>(d.z) * bytesPerVoxel(geometry().type);
        if (std::max({d.x, d.y, d.z}) <= maxEdge && bytes <= maxBytes) return l;
    }
    return -1;
}

Result<std::shared_ptr<const Volume>> BrickedVolume::makeProxy(int maxEdge, std::size_t maxBytes) {
    const int level = proxyLevel(maxEdge, maxBytes);
    if (level < 0)
        return makeError("BrickedVolume::makeProxy(): no level fits " + std::to_string(maxBytes) +
                         " bytes and " + std::to_string(maxEdge) + " voxels per edge");
    auto volume = assembleLevel(level);
    if (!volume) return volume.error();
    mProxyLevel = level;
    return std::make_shared<const Volume>(std::move(*volume));
}

Result<Volume> BrickedVolume::assembleLevel(int level) const {
    if (level < 0 || level >= levelCount())
        return makeError("BrickedVolume::assembleLevel(): no level " + std::to_string(level));
    const PyramidGeometry& g = geometry();
    const PyramidLevel& l = g.levels[static_cast<std::size_t>(level)];
    const std::size_t bpv = bytesPerVoxel(g.type);
    Volume volume;
    try {
        volume = Volume(l.dims, g.type);
    } catch (const std::bad_alloc&) {
        return makeError("BrickedVolume::assembleLevel(): out of memory for level " +
                         std::to_string(level));
    }
    // Stretched to level 0's box (a level of odd-sized parents reaches past
    // it by less than one of its voxels).
    const glm::dvec3 stretch = glm::dvec3(g.levels.front().dims) / glm::dvec3(l.dims);
    volume.spacing = spacing() * stretch;
    // Its voxel 0's centre, in level-0 indices: the two boxes share the
    // corner at index -0.5.
    const glm::dvec3 firstCentre = 0.5 * stretch - 0.5;
    volume.origin = mPlacement.origin + mPlacement.direction * (spacing() * firstCentre);
    volume.direction = mPlacement.direction;
    volume.name = mPlacement.name;
    volume.modality = mPlacement.modality;
    std::vector<std::byte> brick(g.brickBytes());
    const int n = g.interior();
    const int b = g.brickSize;
    for (int bz = 0; bz < l.bricks.z; ++bz)
        for (int by = 0; by < l.bricks.y; ++by)
            for (int bx = 0; bx < l.bricks.x; ++bx) {
                const glm::ivec3 id(bx, by, bz);
                if (Status s = mFile->readBrick(g.brickIndex(level, id), brick); !s)
                    return s.error();
                // Copy the interior rows that lie inside the level.
                const glm::ivec3 lo = id * n;
                const glm::ivec3 hi = glm::min(lo + n, l.dims);
                const auto rowBytes = static_cast<std::size_t>(hi.x - lo.x) * bpv;
                for (int z = lo.z; z < hi.z; ++z)
                    for (int y = lo.y; y < hi.y; ++y) {
                        const glm::ivec3 s = glm::ivec3(lo.x, y, z) - g.brickOrigin(id);
                        const std::size_t from =
                            ((static_cast<std::size_t>(s.z) * b + s.y) * b + s.x) * bpv;
                        const std::size_t to =
                            ((static_cast<std::size_t>(z) * l.dims.y + y) * l.dims.x + lo.x) * bpv;
                        std::memcpy(volume.voxels.data() + to, brick.data() + from, rowBytes);
                    }
            }
    volume.invalidateCache();
    return volume;
}

}  // namespace obscura
