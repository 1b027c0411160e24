#include "obscura/session/DatasetCatalog.h"

#include <array>

#include "obscura/render/Scene.h"
#include "obscura/volume/DemoVolumes.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {

namespace {

bool loadableName(const std::string& name) {
    static constexpr std::array SUFFIXES{".raw", ".raw.gz", ".nrrd", ".nhdr", ".nii", ".nii.gz",
                                         ".mhd", ".mha",    ".tif",  ".tiff", ".vtk", ".vti"};
    for (const char* s : SUFFIXES)
        if (name.ends_with(s)) return true;
    return false;
}

}  // namespace

protocol::DatasetInfo describeVolume(const std::string& id, const Volume& volume) {
    protocol::DatasetInfo info;
    info.id = id;
    info.name = volume.name.empty() ? id : volume.name;
    info.dims = {static_cast<std::uint32_t>(volume.dims.x),
                 static_cast<std::uint32_t>(volume.dims.y),
                 static_cast<std::uint32_t>(volume.dims.z)};
    info.voxelType = scalarTypeName(volume.type);
    info.modality = volume.modality;
    info.spacing = {volume.spacing.x, volume.spacing.y, volume.spacing.z};
    const ValueRange range = volume.valueRange();
    info.valueRange = std::array<double, 2>{range.min, range.max};
    return info;
}

DatasetCatalog::DatasetCatalog(const std::filesystem::path& dataDir) {
    mEntries["demo:phantom"] = "demo:phantom";
    mEntries["demo:cornell"] = "demo:cornell";
    if (dataDir.empty()) return;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dataDir, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_directory(ec) || (entry.is_regular_file(ec) && loadableName(name)))
            mEntries[name] = entry.path().string();
    }
}

std::vector<protocol::DatasetInfo> DatasetCatalog::list() const {
    std::lock_guard lock(mMutex);
    std::vector<protocol::DatasetInfo> out;
    for (const auto& [id, source] : mEntries) {
        if (auto it = mLoaded.find(id); it != mLoaded.end()) {
            out.push_back(it->second.info);
            continue;
        }
        // Not loaded yet: dimensions are unknown until open_dataset.
        protocol::DatasetInfo info;
        info.id = id;
        info.name = id;
        info.voxelType = "unknown";
        info.modality = id.starts_with("demo:") ? "synthetic" : "";
        out.push_back(info);
    }
    return out;
}

std::optional<std::string> DatasetCatalog::sourceOf(const std::string& id) const {
    if (auto it = mEntries.find(id); it != mEntries.end()) return it->second;
    // Sized and stress demos ("demo:phantom:32", "demo:shells") are
    // generated; makeDemoVolume refuses unknown names and sizes.
    if (id.starts_with("demo:")) return id;
    return std::nullopt;
}

Result<LoadedDataset> DatasetCatalog::open(const std::string& id) {
    const auto source = sourceOf(id);
    if (!source) return makeError("no dataset '" + id + "'");
    {
        std::lock_guard lock(mMutex);
        if (auto it = mLoaded.find(id); it != mLoaded.end()) return it->second;
    }
    // Load outside the lock: other sessions keep listing and opening.
    auto volume = source->starts_with("demo:") ? makeDemoVolume(*source) : loadVolume(*source);
    if (!volume) return volume.error();
    LoadedDataset loaded;
    loaded.volumeId = volumeFingerprint(*volume);
    loaded.info = describeVolume(id, *volume);
    loaded.volume = std::make_shared<const Volume>(std::move(*volume));
    std::lock_guard lock(mMutex);
    // Sized demos are client-chosen ids: cache only a few so a client cannot
    // grow the cache without bound.
    if (mEntries.count(id) == 0 && mLoaded.size() >= 16) return loaded;
    auto [it, inserted] = mLoaded.emplace(id, std::move(loaded));
    return it->second;
}

}  // namespace obscura
