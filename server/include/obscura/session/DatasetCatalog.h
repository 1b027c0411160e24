#pragma once
// The datasets a server offers: the built-in demos, the loadable files
// directly inside --data DIR and the datasets clients uploaded. Ids are
// catalog keys, never paths, so a client cannot name a file outside DIR.
// Loaded volumes are shared between sessions.
//
// Uploads are private: only the session that uploaded a dataset lists and
// opens it ("upload:NAME" names one per session). They count against a
// per-session and a global byte quota, stay on disk (not in memory) until
// opened, and are removed when their session ends or their time is up.
#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "obscura/protocol/Types.h"
#include "obscura/util/BackgroundJobs.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {

// The demo a new user sees first: list() puts it at the front, and clients
// that open the first entry (the web client without ?dataset=) open it.
inline constexpr const char* FIRST_VIEW_DATASET = "demo:chest-ct";

class BrickedVolume;     // obscura/render/BrickedVolume.h
class MappedVolumeFile;  // obscura/bricks/MappedVolumeFile.h

struct LoadedDataset {
    std::shared_ptr<const Volume> volume;
    std::uint64_t volumeId = 0;
    protocol::DatasetInfo info;  // with the histogram
    // Large volumes (docs/large-volumes.md): drawn from their brick pyramid;
    // `volume` is then the proxy (a coarser level in one texture).
    std::shared_ptr<BrickedVolume> bricked;
    // Why its pyramid was rebuilt (a damaged cache file); empty if it was not.
    std::string warning;
};

// When data files open bricked (docs/large-volumes.md): raw and NRRD files
// above the threshold or with an edge above maxTextureEdge. Their pyramid
// is built in (or opened from) cacheDir when the dataset is first loaded.
struct BrickingOptions {
    std::uint64_t thresholdBytes = 0;  // 0: never bricked
    int maxTextureEdge = 2048;         // GL 4.5's least GL_MAX_3D_TEXTURE_SIZE
    std::filesystem::path cacheDir;
    std::size_t proxyBytes = std::size_t{256} << 20;     // the proxy volume's most bytes
    std::size_t cpuCacheBytes = std::size_t{512} << 20;  // decompressed bricks in RAM
    // Pyramid builds run as background jobs (openInBackground): one at a
    // time, a few waiting.
    BackgroundJobsOptions jobs{1, 4, 64, {}, {}};
};

class DatasetCatalog {
  public:
    // dataDir empty: the demo volumes only. Uploads are stored in uploadDir.
    // maxVolumeBytes is every load's budget (LoadLimits::maxBytes): headers
    // declaring more are refused before anything is allocated.
    explicit DatasetCatalog(const std::filesystem::path& dataDir,
                            std::filesystem::path uploadDir = {},
                            std::uint64_t maxVolumeBytes = LoadLimits{}.maxBytes);

    // Large data files open bricked (call before the first open).
    void setBricking(BrickingOptions options);

    // --- Pyramids built in the background (docs/large-volumes.md) ---------
    // When open() would build or verify a pyramid (a large file not loaded
    // yet): the id of the background job that loads it, with `owner`'s
    // interest (a job already running for this file is joined, never
    // started twice), or the refusal of a full job queue. nullopt: open()
    // returns without that work. Once the job is Done, open() returns the
    // dataset at once. Blocking (reads the header): call it off the I/O
    // threads.
    // `onProgress` hears every step of the job's progress (on its thread;
    // keep it short) until the job ends or stopWatchingPyramid(owner, id);
    // an owner listens to one job at a time.
    // Last it hears PYRAMID_JOB_FINISHED as the fraction, once the job has
    // finished: its status (pyramidJobs()) then says how.
    using PyramidProgress =
        std::function<void(std::uint32_t taskId, double fraction, const std::string& stage)>;
    static constexpr double PYRAMID_JOB_FINISHED = -1.0;
    std::optional<Result<std::uint32_t>> openInBackground(const std::string& id,
                                                          const std::string& requester,
                                                          BackgroundJobs::Owner owner,
                                                          PyramidProgress onProgress = {});
    // taskId 0: whatever job `owner` listens to.
    void stopWatchingPyramid(BackgroundJobs::Owner owner, std::uint32_t taskId = 0);
    // The jobs' progress (JobStatus::fraction, message), release (the job
    // stops when no owner waits for it) and counts.
    BackgroundJobs& pyramidJobs() { return *mPyramidJobs; }

    // Every entry `requester` may see, with its real dims, type and value
    // range. An entry never opened is loaded once to describe it (blocking;
    // call it off the I/O threads) and only its description is kept.
    // Entries that fail to load are listed with type "unreadable".
    // Histograms are left out. FIRST_VIEW_DATASET comes first, the rest in
    // id order.
    std::vector<protocol::DatasetInfo> list(const std::string& requester = {});
    // Thread-safe; blocks while loading. "demo:phantom:32" picks a demo size;
    // "upload:NAME" is `requester`'s upload of that name.
    Result<LoadedDataset> open(const std::string& id, const std::string& requester = {});

    // What a pyramid build reports to and is stopped by.
    struct BuildHooks {
        std::function<void(double fraction, const std::string& stage)> progress;
        const CancelToken* cancel = nullptr;
    };
    // A volume already in memory (a retrieved PACS series) above the
    // bricking threshold opens bricked as a large file does
    // (BrickedDatasets.cpp): its pyramid is built from memory into the
    // pyramid cache as `cacheName` (a hash of `cacheKey`), or reused when it
    // was made from the same voxels. nullopt when it loads whole. Blocking.
    std::optional<Result<LoadedDataset>> openInMemoryBricked(const std::string& id,
                                                             const Volume& volume,
                                                             const std::string& cacheKey,
                                                             const BuildHooks* hooks) const;

    // Whether an uploaded file may be called `fileName`: a plain name (no
    // directories) with a suffix a loader knows.
    static bool acceptsUploadFileName(const std::string& fileName);
    // Creates the upload directory.
    Status prepareUploadDir() const;
    const std::filesystem::path& uploadDir() const { return mUploadDir; }
    // The data directory (empty: demos only); meshes are read from it too.
    const std::filesystem::path& dataDir() const { return mDataDir; }
    // The catalog id an upload named `name` by `owner` gets
    // ("upload:<name>"), or an error when the name is unusable or taken.
    Result<std::string> uploadId(const std::string& name, const std::string& owner) const;
    // Takes `bytes` of the upload quotas for `owner` before an upload starts:
    // fails (too_large) when `owner` would hold more than `perOwnerCap` or all
    // uploads more than `totalCap`.
    Status reserveUploadBytes(const std::string& owner, std::uint64_t bytes,
                              std::uint64_t perOwnerCap, std::uint64_t totalCap);
    // Gives back a reservation whose upload did not arrive.
    void releaseUploadBytes(const std::string& owner, std::uint64_t bytes);
    // Registers a finished upload stored at `file` (in its own directory
    // inside uploadDir) under `id` for `owner`, after checking that it
    // loads (a raw/NRRD file above the bricking threshold: that its header
    // does; it then opens bricked, its pyramid built in its directory); its
    // `bytes` stay reserved until it is removed. Returns its description.
    Result<protocol::DatasetInfo> addUpload(const std::string& id,
                                            const std::filesystem::path& file,
                                            const std::string& owner, std::uint64_t bytes);
    // Removes `owner`'s uploads (files, descriptions, loaded copies) and
    // gives back their quota. Blocking (file removal).
    void releaseUploads(const std::string& owner);
    // Removes the uploads older than `ttl`. Blocking (file removal).
    void expireUploads(std::chrono::seconds ttl);
    // Bytes all uploads hold or have reserved.
    std::uint64_t uploadBytes() const;

  private:
    struct UploadRecord {
        std::string owner;
        std::uint64_t bytes = 0;
        std::filesystem::path directory;
        std::chrono::steady_clock::time_point added;
    };
    // The key of `id` in the maps below: uploads are keyed per owner.
    static std::string keyOf(const std::string& id, const std::string& requester);
    std::optional<std::string> sourceOf(const std::string& key) const;
    // Never throws: allocation failures become errors.
    Result<LoadedDataset> load(const std::string& id, const std::string& source,
                               const BuildHooks* hooks = nullptr) const;
    static constexpr int HISTOGRAM_BINS = 256;
    static constexpr const char* UPLOAD_PREFIX = "upload:";
    // A raw/NRRD data file above the bricking threshold, opened bricked;
    // nullopt when it is not one (it loads whole). BrickedDatasets.cpp.
    std::optional<Result<LoadedDataset>> loadBricked(const std::string& id,
                                                     const std::string& source,
                                                     const BuildHooks* hooks) const;
    // Every listener of the job for `jobKey` hears of its progress.
    void notifyPyramid(const std::string& jobKey, std::uint32_t taskId, double fraction,
                       const std::string& stage) const;
    // The pyramid jobs' runner, which tells pyramidJobFinished.
    std::unique_ptr<BackgroundJobs> makePyramidJobs();
    // The job's listeners hear PYRAMID_JOB_FINISHED, and listen no more.
    void pyramidJobFinished(std::uint32_t taskId);
    // Whether a volume of these dims and bytes opens bricked.
    bool overBrickingThreshold(glm::ivec3 dims, std::uint64_t bytes) const;
    // The dataset of `source`'s pyramid, opened from `cacheFile` or built
    // into it (`sourceName` names the source in warnings): the bricked
    // volume placed as `header`, its proxy, description and fingerprint.
    Result<LoadedDataset> openPyramidDataset(const std::string& id, const MappedVolumeFile& source,
                                             const std::string& sourceName,
                                             const std::filesystem::path& cacheFile,
                                             const Volume& header, const BuildHooks* hooks) const;
    // The header of a data file that opens bricked (its geometry as the
    // whole-volume loader reads it); nullopt when it loads whole.
    std::optional<Volume> brickedHeader(const std::string& id, const std::string& source) const;
    // Keeps a loaded dataset (as open() does); returns what open() returns.
    Result<LoadedDataset> remember(const std::string& key, const std::string& id,
                                   LoadedDataset loaded);
    // Catalog files may name data files inside dataDir; uploads none.
    LoadLimits limitsFor(const std::string& id, const std::string& source) const;
    // mMutex held: forgets the upload `key` and returns its directory.
    std::filesystem::path forgetUploadLocked(const std::string& key);

    std::filesystem::path mUploadDir;
    std::filesystem::path mDataDir;
    std::uint64_t mMaxVolumeBytes;
    BrickingOptions mBricking;
    mutable std::mutex mMutex;
    std::map<std::string, std::string> mEntries;  // id -> "demo:..." or file path
    std::map<std::string, LoadedDataset> mLoaded;
    std::map<std::string, protocol::DatasetInfo> mDescribed;   // listed, not kept loaded
    std::map<std::string, UploadRecord> mUploads;              // by key
    std::map<std::string, std::uint64_t> mUploadBytesByOwner;  // stored + reserved
    std::uint64_t mUploadBytesTotal = 0;
    struct PyramidListener {
        std::string jobKey;
        std::uint32_t taskId = 0;
        PyramidProgress progress;
    };
    std::map<BackgroundJobs::Owner, PyramidListener> mPyramidListeners;
    std::unique_ptr<BackgroundJobs> mPyramidJobs;
};

// The catalog entry of a volume; with `histogramBins` > 0 also its histogram.
protocol::DatasetInfo describeVolume(const std::string& id, const Volume& volume,
                                     int histogramBins = 0);

}  // namespace obscura
