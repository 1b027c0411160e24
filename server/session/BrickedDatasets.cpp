// The catalog's bricked datasets (docs/large-volumes.md): raw and NRRD
// files above the bricking threshold, and volumes already in memory (a
// retrieved PACS series) above it, open as a pyramid built once into the
// pyramid cache, a bricked volume over it and a proxy of a coarse level.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>

#include <spdlog/spdlog.h>

#include "obscura/bricks/MappedVolumeFile.h"
#include "obscura/bricks/PyramidCache.h"
#include "obscura/render/BrickedVolume.h"
#include "obscura/render/Scene.h"
#include "obscura/session/DatasetCatalog.h"

namespace obscura {

namespace {

// "building the pyramid: 12.3 of 30.0 MB": the fraction in bytes of input.
std::string pyramidStage(double fraction, std::uint64_t inputBytes) {
    char text[96];
    const double mb = static_cast<double>(inputBytes) / 1e6;
    std::snprintf(text, sizeof text, "building the pyramid: %.1f of %.1f MB",
                  std::clamp(fraction, 0.0, 1.0) * mb, mb);
    return text;
}

// A cache file name: a hash of what the pyramid is made from, since file
// names and series UIDs may carry patient data.
std::string cacheName(const std::string& key) {
    char name[32];
    std::snprintf(name, sizeof name, "%016llx.obpyr",
                  static_cast<unsigned long long>(std::hash<std::string>{}(key)));
    return name;
}

// The build options for `header`'s voxels: its spacing, the hooks' cancel,
// and progress to the hooks (each step) and the log (each tenth).
PyramidBuildOptions buildOptions(const std::string& id, const Volume& header,
                                 const DatasetCatalog::BuildHooks* hooks) {
    const std::uint64_t bytes =
        static_cast<std::uint64_t>(header.voxelCount()) * bytesPerVoxel(header.type);
    PyramidBuildOptions build;
    build.spacing = header.spacing;
    auto progress = hooks ? hooks->progress : nullptr;
    build.progress = [id, bytes, progress, reported = -1.0](double f) mutable {
        // The job's progress in bytes of the input (the fraction counts the
        // voxels of every level done).
        if (progress) progress(f, pyramidStage(f, bytes));
        if (f - reported < 0.1 && f < 1.0) return;
        reported = f;
        spdlog::info("dataset {}: pyramid {:.0f}%", id, f * 100.0);
    };
    if (hooks) build.cancel = hooks->cancel;
    return build;
}

double millisecondsSince(std::chrono::steady_clock::time_point t) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

bool DatasetCatalog::overBrickingThreshold(glm::ivec3 dims, std::uint64_t bytes) const {
    if (mBricking.thresholdBytes == 0) return false;
    return bytes > mBricking.thresholdBytes ||
           std::max({dims.x, dims.y, dims.z}) > mBricking.maxTextureEdge;
}

std::optional<Volume> DatasetCatalog::brickedHeader(const std::string& id,
                                                    const std::string& source) const {
    if (mBricking.thresholdBytes == 0 || source.starts_with("demo:")) return std::nullopt;
    // Closed again: loadBricked maps it for the pyramid.
    auto mapped = MappedVolumeFile::open(source);
    if (!mapped) return std::nullopt;  // not raw/NRRD: the loaders decide
    if (!overBrickingThreshold(mapped->dims(), mapped->dataBytes())) return std::nullopt;
    // The geometry comes from the header, as the whole-volume loaders read
    // it; a layout they read differently (a raw file's sidecar) loads
    // whole, as does a header they refuse (they say why).
    auto header = readVolumeHeader(source, limitsFor(id, source));
    if (!header || header->dims != mapped->dims() || header->type != mapped->type())
        return std::nullopt;
    return std::move(*header);
}

std::optional<Result<LoadedDataset>> DatasetCatalog::loadBricked(const std::string& id,
                                                                 const std::string& source,
                                                                 const BuildHooks* hooks) const {
    auto header = brickedHeader(id, source);
    if (!header) return std::nullopt;
    // An upload's pyramid lives in the upload's own directory: it goes when
    // the upload goes (its owner leaves, or upload_ttl_s).
    const std::filesystem::path cacheDir = id.starts_with(UPLOAD_PREFIX)
                                               ? std::filesystem::path(source).parent_path()
                                               : mBricking.cacheDir;
    auto mapped = MappedVolumeFile::open(source);
    if (!mapped) return Result<LoadedDataset>(mapped.error());
    return openPyramidDataset(id, *mapped, std::filesystem::path(source).filename().string(),
                              cacheDir / cacheName(source), *header, hooks);
}

std::optional<Result<LoadedDataset>> DatasetCatalog::openInMemoryBricked(
    const std::string& id, const Volume& volume, const std::string& cacheKey,
    const BuildHooks* hooks) const {
    if (!overBrickingThreshold(volume.dims, volume.byteSize())) return std::nullopt;
    // Content, not the source's size and time: the same series retrieved
    // again finds its pyramid.
    auto view = MappedVolumeFile::view(volume, volumeFingerprint(volume));
    if (!view) return std::nullopt;  // a type the pyramid does not hold: whole
    return openPyramidDataset(id, *view, volume.name, mBricking.cacheDir / cacheName(cacheKey),
                              volume, hooks);
}

Result<LoadedDataset> DatasetCatalog::openPyramidDataset(
    const std::string& id, const MappedVolumeFile& source, const std::string& sourceName,
    const std::filesystem::path& cacheFile, const Volume& header, const BuildHooks* hooks) const {
    std::error_code ec;
    std::filesystem::create_directories(cacheFile.parent_path(), ec);
    spdlog::info("dataset {}: opening bricked ({} MB)", id, source.dataBytes() >> 20);
    if (hooks && hooks->progress) hooks->progress(0.0, "opening the pyramid cache");
    const auto cacheStart = std::chrono::steady_clock::now();
    auto cache = openOrBuildPyramid(source, sourceName, cacheFile, buildOptions(id, header, hooks));
    if (!cache) return cache.error();
    const double pyramidMs = millisecondsSince(cacheStart);
    if (!cache->warning.empty()) spdlog::warn("dataset {}: {}", id, cache->warning);
    const auto start = std::chrono::steady_clock::now();
    auto bricked = std::make_shared<BrickedVolume>(
        std::make_shared<const PyramidFile>(std::move(cache->file)), mBricking.cpuCacheBytes);
    bricked->setPlacement({header.origin, header.direction, header.name, header.modality});
    auto proxy = bricked->makeProxy(mBricking.maxTextureEdge, mBricking.proxyBytes);
    if (!proxy) return proxy.error();
    const double proxyMs = millisecondsSince(start);
    LoadedDataset loaded;
    loaded.bricked = bricked;
    loaded.volume = *proxy;
    loaded.warning = std::move(cache->warning);
    loaded.volumeId = volumeFingerprint(**proxy) ^ bricked->file().header().sourceFingerprint;
    loaded.info = describeVolume(id, **proxy, HISTOGRAM_BINS);
    const double totalMs = millisecondsSince(start);
    spdlog::info(
        "dataset {}: opened bricked in {:.0f} ms (pyramid {:.0f}, level-{} proxy {:.0f}, "
        "fingerprint and histogram {:.0f})",
        id, pyramidMs + totalMs, pyramidMs, bricked->proxyLevel(), proxyMs, totalMs - proxyMs);
    // The dataset is level 0, whatever the proxy's size.
    const glm::ivec3 dims0 = bricked->geometry().levels.front().dims;
    loaded.info.dims = {static_cast<std::uint32_t>(dims0.x), static_cast<std::uint32_t>(dims0.y),
                        static_cast<std::uint32_t>(dims0.z)};
    const glm::dvec3 spacing0 = bricked->spacing();
    loaded.info.spacing = {spacing0.x, spacing0.y, spacing0.z};
    return loaded;
}

}  // namespace obscura
