#pragma once
// The pyramid of a volume file, cached on disk: opened when the cache file
// is intact (header, index and every brick checksum) and was made from this
// very source file (size and mtime); otherwise rebuilt, with a warning when
// an existing file was damaged rather than merely stale.
#include <filesystem>
#include <string>

#include "obscura/bricks/PyramidBuilder.h"
#include "obscura/bricks/PyramidFile.h"

namespace obscura {

struct PyramidCacheResult {
    PyramidFile file;
    bool rebuilt = false;
    std::string warning;      // why an existing cache file was not used; empty if none
    PyramidBuildStats stats;  // of the rebuild
};

Result<PyramidCacheResult> openOrBuildPyramid(const std::filesystem::path& source,
                                              const std::filesystem::path& cacheFile,
                                              const PyramidBuildOptions& options = {});

}  // namespace obscura
