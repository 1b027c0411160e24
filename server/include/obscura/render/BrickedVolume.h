#pragma once
// A volume rendered from its brick pyramid (docs/large-volumes.md,
// "Rendering bricked volumes"): the opened pyramid file, the CPU brick cache
// in front of it, and the value range of level 0 (from the index, so no
// brick is read for it). Thread-safe: the brick loader's threads read
// bricks while the GL thread renders. A Scene holds it beside its `volume`,
// which is then a proxy (a coarser level in one texture) for the methods
// that need whole-volume structures.
#include <atomic>
#include <cstddef>
#include <memory>
#include <string>

#include <glm/glm.hpp>

#include "obscura/bricks/BrickCache.h"
#include "obscura/bricks/PyramidFile.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// How the renderer draws a bricked volume (the server's configuration).
struct BrickedRenderOptions {
    std::size_t poolBytes = 0;  // GPU brick atlas; 0: half the GPU memory budget
    // Allocated at once (the atlas grows on demand up to poolBytes); 0: the
    // pinned coarsest level's slots.
    std::size_t poolInitialBytes = 0;
    int uploadsPerFrame = 64;  // bricks uploaded before one frame
    int loaderThreads = 2;     // bricks decompressed in the background
};

// Where level 0 lies in patient space and what it shows, from the source
// file's header (the pyramid file stores the spacing alone): the proxy
// carries it as a whole load of the file would.
struct VolumePlacement {
    glm::dvec3 origin{0.0};     // patient position of level 0's voxel (0, 0, 0), mm
    glm::dmat3 direction{1.0};  // as Volume::direction
    std::string name;
    std::string modality;
};

class BrickedVolume {
  public:
    BrickedVolume(std::shared_ptr<const PyramidFile> file, std::size_t cpuCacheBytes);

    const PyramidGeometry& geometry() const { return mFile->geometry(); }
    const PyramidFile& file() const { return *mFile; }
    BrickCache& cache() const { return *mCache; }
    int levelCount() const { return static_cast<int>(geometry().levels.size()); }
    // Stored values of level 0 (every voxel lies in some brick's range).
    ValueRange valueRange() const { return mRange; }
    glm::dvec3 spacing() const { return mFile->header().spacing; }
    // mm per voxel of `level`: 2^level voxels of level 0.
    glm::dvec3 levelSpacing(int level) const;

    // Call before makeProxy and before sharing the volume.
    void setPlacement(VolumePlacement placement) { mPlacement = std::move(placement); }
    const VolumePlacement& placement() const { return mPlacement; }

    // The finest level with at most `maxEdge` voxels per axis and `maxBytes`
    // bytes, for a proxy volume; -1 when not even the coarsest fits.
    int proxyLevel(int maxEdge, std::size_t maxBytes) const;
    // The proxy for methods that need the whole volume in one texture:
    // proxyLevel(maxEdge, maxBytes) assembled, remembered as proxyLevel().
    Result<std::shared_ptr<const Volume>> makeProxy(int maxEdge, std::size_t maxBytes);
    int proxyLevel() const { return mProxyLevel.load(); }
    // Level `level` as one in-memory volume (the interiors of its bricks),
    // spacing stretched so that it covers the box of level 0 exactly.
    Result<Volume> assembleLevel(int level) const;

    BrickedRenderOptions options;

  private:
    std::shared_ptr<const PyramidFile> mFile;
    std::unique_ptr<BrickCache> mCache;
    ValueRange mRange;
    VolumePlacement mPlacement;
    std::atomic<int> mProxyLevel{-1};
};

}  // namespace obscura
