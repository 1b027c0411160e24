#pragma once
// The pyramid of a volume file, cached on disk: opened when the cache file
// is intact (header, index and every brick checksum) and was made from this
// very source file (size and mtime); otherwise rebuilt, with a warning when
// an existing file was damaged rather than merely stale. A source in memory
// (MappedVolumeFile::view) is known by the fingerprint its view carries.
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
// The same for a source already open (a file or a view of memory); `name`
// says what it is in warnings.
Result<PyramidCacheResult> openOrBuildPyramid(const MappedVolumeFile& source,
                                              const std::string& name,
                                              const std::filesystem::path& cacheFile,
                                              const PyramidBuildOptions& options = {});

}  // namespace obscura
