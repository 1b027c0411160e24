#include "obscura/bricks/PyramidCache.h"

#include <spdlog/spdlog.h>

namespace obscura {

Result<PyramidCacheResult> openOrBuildPyramid(const std::filesystem::path& source,
                                              const std::filesystem::path& cacheFile,
                                              const PyramidBuildOptions& options) {
    auto volume = MappedVolumeFile::open(source);
    if (!volume) return volume.error();
    return openOrBuildPyramid(*volume, source.filename().string(), cacheFile, options);
}

Result<PyramidCacheResult> openOrBuildPyramid(const MappedVolumeFile& source,
                                              const std::string& name,
                                              const std::filesystem::path& cacheFile,
                                              const PyramidBuildOptions& options) {
    PyramidCacheResult result;
    std::error_code ec;
    if (std::filesystem::exists(cacheFile, ec)) {
        auto cached = PyramidFile::open(cacheFile, /*verifyBricks=*/true);
        if (cached && cached->header().sourceFingerprint == source.fingerprint() &&
            cached->geometry().dims == source.dims() && cached->geometry().type == source.type() &&
            cached->geometry().brickSize == options.brickSize &&
            cached->geometry().apron == options.apron &&
            cached->header().spacing == options.spacing) {
            result.file = std::move(*cached);
            return result;
        }
        result.warning =
            cached ? "the cache was made from another version of " + name + " or with other options"
                   : "the cache file is damaged (" + cached.message() + ")";
        if (!cached)
            spdlog::warn("pyramid cache {}: {}; rebuilding", cacheFile.string(), result.warning);
        else
            spdlog::info("pyramid cache {}: {}; rebuilding", cacheFile.string(), result.warning);
    }
    auto stats = buildPyramid(source, cacheFile, options);
    if (!stats) return stats.error();
    auto built = PyramidFile::open(cacheFile);
    if (!built) return makeError("openOrBuildPyramid(): the rebuilt file: " + built.message());
    result.file = std::move(*built);
    result.rebuilt = true;
    result.stats = *stats;
    return result;
}

}  // namespace obscura
