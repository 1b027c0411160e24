#include "obscura/session/DatasetCatalog.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <exception>
#include <functional>
#include <new>

#include <spdlog/spdlog.h>

#include "obscura/bricks/MappedVolumeFile.h"
#include "obscura/bricks/PyramidCache.h"
#include "obscura/protocol/DecodeError.h"
#include "obscura/render/BrickedVolume.h"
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

// Upload names become part of a catalog id and of a file name.
bool plainName(const std::string& name) {
    if (name.empty() || name.size() > 128) return false;
    for (char c : name) {
        const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') ||
                        (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
        if (!ok) return false;
    }
    return name.front() != '.';
}

// A volume known by its header alone (no voxels, so no value range).
protocol::DatasetInfo describeHeader(const std::string& id, const Volume& header) {
    protocol::DatasetInfo info;
    info.id = id;
    info.name = header.name.empty() ? id : header.name;
    info.dims = {static_cast<std::uint32_t>(header.dims.x),
                 static_cast<std::uint32_t>(header.dims.y),
                 static_cast<std::uint32_t>(header.dims.z)};
    info.voxelType = scalarTypeName(header.type);
    info.modality = header.modality;
    info.spacing = {header.spacing.x, header.spacing.y, header.spacing.z};
    return info;
}

}  // namespace

protocol::DatasetInfo describeVolume(const std::string& id, const Volume& volume,
                                     int histogramBins) {
    protocol::DatasetInfo info = describeHeader(id, volume);
    // The histogram first: an integer volume's gives the range in the same
    // pass (Volume::histogram), one read of the voxels fewer.
    auto histogram = volume.histogram(histogramBins);
    const ValueRange range = volume.valueRange();
    info.valueRange = std::array<double, 2>{range.min, range.max};
    if (histogramBins > 0)
        info.histogram = protocol::DatasetHistogram{std::move(histogram), {range.min, range.max}};
    return info;
}

DatasetCatalog::DatasetCatalog(const std::filesystem::path& dataDir,
                               std::filesystem::path uploadDir, std::uint64_t maxVolumeBytes)
    : mUploadDir(std::move(uploadDir)),
      mDataDir(dataDir),
      mMaxVolumeBytes(maxVolumeBytes),
      mPyramidJobs(makePyramidJobs()) {
    mEntries[FIRST_VIEW_DATASET] = FIRST_VIEW_DATASET;
    mEntries["demo:phantom"] = "demo:phantom";
    mEntries["demo:cornell"] = "demo:cornell";
    mEntries["demo:cornell-hard"] = "demo:cornell-hard";
    if (dataDir.empty()) return;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(dataDir, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_directory(ec) || (entry.is_regular_file(ec) && loadableName(name)))
            mEntries[name] = entry.path().string();
    }
    // "x.raw" next to "x.mhd" or "x.nhdr" is that header's voxel file, not
    // a dataset of its own (it has no dimensions in its name).
    std::erase_if(mEntries, [&](const auto& entry) {
        const std::string& name = entry.first;
        for (const char* suffix : {".raw", ".raw.gz"}) {
            if (!name.ends_with(suffix)) continue;
            const std::string stem = name.substr(0, name.size() - std::strlen(suffix));
            if (mEntries.count(stem + ".mhd") != 0 || mEntries.count(stem + ".nhdr") != 0)
                return true;
        }
        return false;
    });
}

Status DatasetCatalog::prepareUploadDir() const {
    if (mUploadDir.empty()) return {};
    std::error_code ec;
    std::filesystem::create_directories(mUploadDir, ec);
    if (ec)
        return makeError("cannot create upload directory " + mUploadDir.string() + ": " +
                         ec.message());
    return {};
}

std::string DatasetCatalog::keyOf(const std::string& id, const std::string& requester) {
    // Another session's upload of the same name is another key: it can be
    // neither opened nor detected from here.
    return id.starts_with(UPLOAD_PREFIX) ? requester + "|" + id : id;
}

std::vector<protocol::DatasetInfo> DatasetCatalog::list(const std::string& requester) {
    struct Listed {
        std::string key, id, source;
    };
    std::vector<Listed> entries;
    {
        std::lock_guard lock(mMutex);
        for (const auto& [key, source] : mEntries) {
            auto upload = mUploads.find(key);
            if (upload == mUploads.end())
                entries.push_back({key, key, source});
            else if (upload->second.owner == requester)
                entries.push_back({key, key.substr(requester.size() + 1), source});
        }
    }
    std::vector<protocol::DatasetInfo> out;
    for (const auto& [key, id, source] : entries) {
        {
            std::lock_guard lock(mMutex);
            if (auto it = mLoaded.find(key); it != mLoaded.end()) {
                out.push_back(it->second.info);
                out.back().histogram.reset();
                continue;
            }
            if (auto it = mDescribed.find(key); it != mDescribed.end()) {
                out.push_back(it->second);
                continue;
            }
        }
        // Never opened: none of the loaders can read dimensions without the
        // voxels for every format (gzip, DICOM series), so load once, keep
        // the description and drop the voxels.
        protocol::DatasetInfo info;
        if (auto header = brickedHeader(id, source)) {
            // Large files: their header alone (no value range); building
            // the pyramid is open_dataset's work, in the background.
            info = describeHeader(id, *header);
        } else if (auto loaded = load(id, source)) {
            info = loaded->info;
            info.histogram.reset();
        } else {
            spdlog::warn("dataset {}: {}", id, loaded.message());
            info.id = id;
            info.name = id;
            info.voxelType = "unreadable";
        }
        std::lock_guard lock(mMutex);
        mDescribed[key] = info;
        out.push_back(std::move(info));
    }
    std::stable_partition(out.begin(), out.end(), [](const protocol::DatasetInfo& d) {
        return d.id == FIRST_VIEW_DATASET;
    });
    return out;
}

std::optional<std::string> DatasetCatalog::sourceOf(const std::string& key) const {
    std::lock_guard lock(mMutex);
    if (auto it = mEntries.find(key); it != mEntries.end()) return it->second;
    // Sized and stress demos ("demo:phantom:32", "demo:shells") are
    // generated; makeDemoVolume refuses unknown names and sizes.
    if (key.starts_with("demo:")) return key;
    return std::nullopt;
}

LoadLimits DatasetCatalog::limitsFor(const std::string& id, const std::string& source) const {
    LoadLimits limits;
    limits.maxBytes = mMaxVolumeBytes;
    if (id.starts_with(UPLOAD_PREFIX)) {
        limits.detachedData = DetachedData::Refused;
        // Messages then name the uploaded file alone, not the server's layout.
        limits.root = std::filesystem::path(source).parent_path();
    } else {
        limits.root = mDataDir;
    }
    return limits;
}

Result<LoadedDataset> DatasetCatalog::load(const std::string& id, const std::string& source,
                                           const BuildHooks* hooks) const {
    // Runs on pool threads: an exception escaping would end the process.
    try {
        if (!source.starts_with("demo:"))
            if (auto bricked = loadBricked(id, source, hooks)) return std::move(*bricked);
        auto volume = source.starts_with("demo:") ? makeDemoVolume(source)
                                                  : loadVolume(source, limitsFor(id, source));
        if (!volume) return volume.error();
        LoadedDataset loaded;
        loaded.volumeId = volumeFingerprint(*volume);
        loaded.info = describeVolume(id, *volume, HISTOGRAM_BINS);
        loaded.volume = std::make_shared<const Volume>(std::move(*volume));
        return loaded;
    } catch (const std::bad_alloc&) {
        return makeError("dataset '" + id + "': out of memory while loading it");
    } catch (const std::exception& e) {
        // what() may name server paths (std::filesystem_error): log it only.
        spdlog::error("dataset {}: loading threw: {}", id, e.what());
        return makeError("dataset '" + id + "': internal error while loading it");
    }
}

Result<LoadedDataset> DatasetCatalog::open(const std::string& id, const std::string& requester) {
    const std::string key = keyOf(id, requester);
    const auto source = sourceOf(key);
    if (!source) return makeError("no dataset '" + protocol::clipForEcho(id, 160) + "'");
    {
        std::lock_guard lock(mMutex);
        if (auto it = mLoaded.find(key); it != mLoaded.end()) return it->second;
    }
    // Load outside the lock: other sessions keep listing and opening.
    auto loaded = load(id, *source);
    if (!loaded) return loaded.error();
    return remember(key, id, std::move(*loaded));
}

Result<LoadedDataset> DatasetCatalog::remember(const std::string& key, const std::string& id,
                                               LoadedDataset loaded) {
    std::lock_guard lock(mMutex);
    // Sized demos are client-chosen ids: cache only a few so a client cannot
    // grow the cache without bound.
    if (mEntries.count(key) == 0 && mLoaded.size() >= 16) return loaded;
    // An upload removed while it loaded is not cached again.
    if (id.starts_with(UPLOAD_PREFIX) && mUploads.count(key) == 0) return loaded;
    auto [it, inserted] = mLoaded.emplace(key, std::move(loaded));
    return it->second;
}

void DatasetCatalog::setBricking(BrickingOptions options) {
    mBricking = std::move(options);
    mPyramidJobs = makePyramidJobs();
}

std::unique_ptr<BackgroundJobs> DatasetCatalog::makePyramidJobs() {
    BackgroundJobsOptions jobs = mBricking.jobs;
    jobs.onFinished = [this](std::uint32_t taskId) { pyramidJobFinished(taskId); };
    return std::make_unique<BackgroundJobs>(std::move(jobs));
}

std::optional<Result<std::uint32_t>> DatasetCatalog::openInBackground(const std::string& id,
                                                                      const std::string& requester,
                                                                      BackgroundJobs::Owner owner,
                                                                      PyramidProgress onProgress) {
    const std::string key = keyOf(id, requester);
    const auto source = sourceOf(key);
    if (!source) return std::nullopt;  // open() says why
    {
        std::lock_guard lock(mMutex);
        if (mLoaded.count(key) != 0) return std::nullopt;
    }
    if (!brickedHeader(id, *source)) return std::nullopt;
    // One job per file: a second session joins it. Ids of large files are
    // catalog entries, never a requester's, so the job is everyone's.
    const std::string jobKey = "pyramid:" + key;
    auto work = [this, key, id, jobKey, source = *source](JobControl& job) -> Status {
        BuildHooks hooks;
        hooks.progress = [&](double fraction, const std::string& stage) {
            job.progress(fraction, stage);
            notifyPyramid(jobKey, job.id(), fraction, stage);
        };
        hooks.cancel = &job.cancelToken();
        auto loaded = load(id, source, &hooks);
        if (!loaded) return loaded.error();
        (void)remember(key, id, std::move(*loaded));
        return {};
    };
    auto job = mPyramidJobs->submit(jobKey, owner, std::move(work));
    if (job && onProgress) {
        std::lock_guard lock(mMutex);
        mPyramidListeners[owner] = {jobKey, *job, std::move(onProgress)};
    }
    return job;
}

void DatasetCatalog::stopWatchingPyramid(BackgroundJobs::Owner owner, std::uint32_t taskId) {
    std::lock_guard lock(mMutex);
    auto it = mPyramidListeners.find(owner);
    if (it != mPyramidListeners.end() && (taskId == 0 || it->second.taskId == taskId))
        mPyramidListeners.erase(it);
}

void DatasetCatalog::notifyPyramid(const std::string& jobKey, std::uint32_t taskId, double fraction,
                                   const std::string& stage) const {
    std::vector<PyramidProgress> listeners;
    {
        std::lock_guard lock(mMutex);
        for (const auto& [owner, l] : mPyramidListeners)
            if (l.jobKey == jobKey) listeners.push_back(l.progress);
    }
    for (const auto& progress : listeners) progress(taskId, fraction, stage);
}

void DatasetCatalog::pyramidJobFinished(std::uint32_t taskId) {
    std::vector<PyramidProgress> listeners;
    {
        std::lock_guard lock(mMutex);
        for (auto it = mPyramidListeners.begin(); it != mPyramidListeners.end();) {
            if (it->second.taskId != taskId) {
                ++it;
                continue;
            }
            listeners.push_back(std::move(it->second.progress));
            it = mPyramidListeners.erase(it);
        }
    }
    for (const auto& progress : listeners) progress(taskId, PYRAMID_JOB_FINISHED, "finished");
}

bool DatasetCatalog::acceptsUploadFileName(const std::string& fileName) {
    return plainName(fileName) && loadableName(fileName);
}

Result<std::string> DatasetCatalog::uploadId(const std::string& name,
                                             const std::string& owner) const {
    if (!plainName(name))
        return makeError(
            "upload name must be 1-128 characters of A-Z a-z 0-9 - _ . "
            "(not starting with '.')");
    std::string id = UPLOAD_PREFIX + name;
    std::lock_guard lock(mMutex);
    if (mEntries.count(keyOf(id, owner)) != 0)
        return makeError("a dataset '" + id + "' exists already");
    return id;
}

Status DatasetCatalog::reserveUploadBytes(const std::string& owner, std::uint64_t bytes,
                                          std::uint64_t perOwnerCap, std::uint64_t totalCap) {
    std::lock_guard lock(mMutex);
    std::uint64_t& mine = mUploadBytesByOwner[owner];
    if (bytes > perOwnerCap || mine > perOwnerCap - bytes) {
        // Copied first: erasing the entry frees what `mine` refers to.
        const std::uint64_t held = mine;
        if (held == 0) mUploadBytesByOwner.erase(owner);
        return makeError("upload quota: this session may hold " + std::to_string(perOwnerCap) +
                         " bytes of uploads (upload_quota_session_bytes) and holds " +
                         std::to_string(held));
    }
    if (bytes > totalCap || mUploadBytesTotal > totalCap - bytes) {
        if (mine == 0) mUploadBytesByOwner.erase(owner);
        return makeError(
            "upload quota: the server's uploads are full "
            "(upload_quota_total_bytes); try again later");
    }
    mine += bytes;
    mUploadBytesTotal += bytes;
    return {};
}

void DatasetCatalog::releaseUploadBytes(const std::string& owner, std::uint64_t bytes) {
    std::lock_guard lock(mMutex);
    auto it = mUploadBytesByOwner.find(owner);
    if (it == mUploadBytesByOwner.end()) return;
    bytes = std::min(bytes, it->second);
    it->second -= bytes;
    mUploadBytesTotal -= std::min(bytes, mUploadBytesTotal);
    if (it->second == 0) mUploadBytesByOwner.erase(it);
}

Result<protocol::DatasetInfo> DatasetCatalog::addUpload(const std::string& id,
                                                        const std::filesystem::path& file,
                                                        const std::string& owner,
                                                        std::uint64_t bytes) {
    // A large raw/NRRD upload is checked and described from its header, as
    // a large data file is listed: its pyramid is open_dataset's work, in
    // the background. Anything else is loaded once to check it.
    protocol::DatasetInfo info;
    if (auto header = brickedHeader(id, file.string())) {
        info = describeHeader(id, *header);
    } else {
        auto loaded = load(id, file.string());
        if (!loaded) return loaded.error();
        info = std::move(loaded->info);
    }
    const std::string key = keyOf(id, owner);
    std::lock_guard lock(mMutex);
    if (mEntries.count(key) != 0) return makeError("a dataset '" + id + "' exists already");
    mEntries[key] = file.string();
    // Only the description stays in memory; the voxels are read again from
    // disk when the dataset is opened.
    protocol::DatasetInfo described = info;
    described.histogram.reset();
    mDescribed[key] = std::move(described);
    mUploads[key] =
        UploadRecord{owner, bytes, file.parent_path(), std::chrono::steady_clock::now()};
    return info;
}

std::filesystem::path DatasetCatalog::forgetUploadLocked(const std::string& key) {
    auto it = mUploads.find(key);
    if (it == mUploads.end()) return {};
    std::filesystem::path directory = it->second.directory;
    auto owner = mUploadBytesByOwner.find(it->second.owner);
    if (owner != mUploadBytesByOwner.end()) {
        const std::uint64_t bytes = std::min(it->second.bytes, owner->second);
        owner->second -= bytes;
        mUploadBytesTotal -= std::min(bytes, mUploadBytesTotal);
        if (owner->second == 0) mUploadBytesByOwner.erase(owner);
    }
    mEntries.erase(key);
    mLoaded.erase(key);
    mDescribed.erase(key);
    mUploads.erase(it);
    return directory;
}

namespace {

void removeUploadDirectories(const std::vector<std::filesystem::path>& directories) {
    for (const auto& directory : directories) {
        std::error_code ec;
        std::filesystem::remove_all(directory, ec);
        if (ec) spdlog::warn("cannot remove an upload directory: {}", ec.message());
    }
}

}  // namespace

void DatasetCatalog::releaseUploads(const std::string& owner) {
    std::vector<std::filesystem::path> directories;
    {
        std::lock_guard lock(mMutex);
        std::vector<std::string> keys;
        for (const auto& [key, record] : mUploads)
            if (record.owner == owner) keys.push_back(key);
        for (const auto& key : keys) directories.push_back(forgetUploadLocked(key));
    }
    removeUploadDirectories(directories);
}

void DatasetCatalog::expireUploads(std::chrono::seconds ttl) {
    const auto now = std::chrono::steady_clock::now();
    std::vector<std::filesystem::path> directories;
    {
        std::lock_guard lock(mMutex);
        std::vector<std::string> keys;
        for (const auto& [key, record] : mUploads)
            if (now - record.added >= ttl) keys.push_back(key);
        for (const auto& key : keys) directories.push_back(forgetUploadLocked(key));
    }
    if (!directories.empty()) spdlog::info("{} upload(s) expired", directories.size());
    removeUploadDirectories(directories);
}

std::uint64_t DatasetCatalog::uploadBytes() const {
    std::lock_guard lock(mMutex);
    return mUploadBytesTotal;
}

}  // namespace obscura
