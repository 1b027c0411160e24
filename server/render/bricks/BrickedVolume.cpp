#include "obscura/render/BrickedVolume.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <vector>

#include "obscura/util/ParallelRanges.h"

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

namespace {

// Threads reading a proxy's bricks; more gain little on one file.
constexpr std::size_t MAX_ASSEMBLY_THREADS = 8;

// Copies the interior rows of brick `id` of level `l` that lie inside it.
void copyInterior(const PyramidGeometry& g, const PyramidLevel& l, glm::ivec3 id,
                  const std::vector<std::byte>& brick, std::vector<std::byte>& voxels) {
    const std::size_t bpv = bytesPerVoxel(g.type);
    const int b = g.brickSize;
    const glm::ivec3 lo = id * g.interior();
    const glm::ivec3 hi = glm::min(lo + g.interior(), l.dims);
    const auto rowBytes = static_cast<std::size_t>(hi.x - lo.x) * bpv;
    for (int z = lo.z; z < hi.z; ++z)
        for (int y = lo.y; y < hi.y; ++y) {
            const glm::ivec3 s = glm::ivec3(lo.x, y, z) - g.brickOrigin(id);
            const std::size_t from = ((static_cast<std::size_t>(s.z) * b + s.y) * b + s.x) * bpv;
            const std::size_t to =
                ((static_cast<std::size_t>(z) * l.dims.y + y) * l.dims.x + lo.x) * bpv;
            std::memcpy(voxels.data() + to, brick.data() + from, rowBytes);
        }
}

}  // namespace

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
    // Each brick is read, checked and decompressed on one of several threads:
    // one thread took 0.6 s of a bricked dataset's 1.0 s open for a 192 MiB
    // proxy. Bricks copy into disjoint boxes of the level.
    const std::size_t count = static_cast<std::size_t>(l.bricks.x) *
                              static_cast<std::size_t>(l.bricks.y) *
                              static_cast<std::size_t>(l.bricks.z);
    FirstFailure failure;
    parallelRanges(count, MAX_ASSEMBLY_THREADS, [&](std::size_t begin, std::size_t end) {
        try {
            std::vector<std::byte> brick(g.brickBytes());
            for (std::size_t i = begin; i < end && !failure.failed(); ++i) {
                const glm::ivec3 id(static_cast<int>(i % static_cast<std::size_t>(l.bricks.x)),
                                    static_cast<int>(i / static_cast<std::size_t>(l.bricks.x) %
                                                     static_cast<std::size_t>(l.bricks.y)),
                                    static_cast<int>(i / (static_cast<std::size_t>(l.bricks.x) *
                                                          static_cast<std::size_t>(l.bricks.y))));
                if (Status s = mFile->readBrick(g.brickIndex(level, id), brick); !s)
                    return failure.set(std::move(s));
                copyInterior(g, l, id, brick, volume.voxels);
            }
        } catch (const std::bad_alloc&) {
            failure.set(makeError("BrickedVolume::assembleLevel(): out of memory"));
        }
    });
    if (Status s = failure.take(); !s) return s.error();
    volume.invalidateCache();
    return volume;
}

}  // namespace obscura
