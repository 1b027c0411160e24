#pragma once
// Streams a raw/NRRD volume into a bricked, zstd-compressed pyramid file
// (PyramidFormat.h) without ever holding the volume in memory: level 0 is
// read from the memory-mapped source one z-slab of bricks at a time, and
// each slab is also box-filtered into the next level, which goes to a
// temporary raw file and is bricked the same way after it. Background
// friendly: progress callback, cancel token, no exception escapes.
#include <cstdint>
#include <filesystem>
#include <functional>

#include "obscura/bricks/MappedVolumeFile.h"
#include "obscura/util/CancelToken.h"
#include "obscura/util/Result.h"

namespace obscura {

struct PyramidBuildOptions {
    int brickSize = 64;
    // Two voxels: phong's gradient taps a voxel from any sample then filter
    // within the sample's brick (shaders/bricked_volume.glsl); one suffices
    // for trilinear samples alone. A cached pyramid of another apron is
    // rebuilt (PyramidCache).
    int apron = 2;
    int compressionLevel = 1;  // zstd; negative levels are faster and larger
    int threads = 2;           // compression and filtering workers
    glm::dvec3 spacing{1.0};
    std::function<void(double)> progress;  // fraction done, from the calling thread
    const CancelToken* cancel = nullptr;
};

struct PyramidBuildStats {
    double seconds = 0.0;
    std::uint64_t inputBytes = 0;   // of level 0
    std::uint64_t outputBytes = 0;  // of the pyramid file
    std::uint64_t bricks = 0;
    std::uint64_t constantBricks = 0;
    int levels = 0;
};

// Writes `output` (via output + ".part", renamed when complete; temporary
// level files beside it are removed either way).
Result<PyramidBuildStats> buildPyramid(const MappedVolumeFile& source,
                                       const std::filesystem::path& output,
                                       const PyramidBuildOptions& options = {});

}  // namespace obscura
