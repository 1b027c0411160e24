#pragma once
// Where the lhist method gets its preprocessing from: one store per process
// (the server's render service, or each CLI run), thread-safe. A request for
// a (volume, parameters) pair is answered from a small in-memory LRU, else
// from the disk cache, else by computing it: at once in the caller's thread
// (synchronous stores: CLI tools, tests) or as a BackgroundJobs job while
// the caller gets the task's progress (the server). However many sessions
// ask, one job runs per key and all of them share its result.
//
// Background requests name a requester (a session): it waits for the job
// of the key it asked for last, and for no other. A requester that asks
// for another key, cancels, or is released (its session ended, or its
// frames need no lhist any more) stops waiting; a job nobody waits for
// stops, and its key can be started again. A cancel holds only for the
// requester that cancelled: its later requests of that key answer
// `failed` ("cancelled") until it asks for something else or is released,
// while other requesters start or share the job. A job that failed stays
// failed for its key (recomputing would fail the same way) among the last
// few failures; a full job queue refuses a request (`refused`), which a
// later frame simply repeats.
#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "obscura/render/BackgroundTasks.h"
#include "obscura/util/BackgroundJobs.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "render/lhist/ClusteredHistograms.h"
#include "render/lhist/LhistPreprocess.h"

namespace obscura {

struct LhistStoreOptions {
    std::filesystem::path cacheDirectory;  // empty: no disk cache
    // Disk cache cap: the least recently used files go first (LhistCache).
    std::uint64_t cacheMaxBytes = std::uint64_t{2048} << 20;
    bool background = false;
    BackgroundJobsOptions jobs;     // background stores: workers and queue
    std::size_t memoryEntries = 4;  // results kept in memory (LRU)
    int threads = 0;                // per job; 0 = all cores
    bool logProgress = false;       // progress lines on stderr
};

// The preprocessing as a frame sees it: ready, or not (the method then
// draws its fallback): the background task computing it, or one that was
// cancelled or failed (`failed`, with the reason in `message`), or refused.
struct LhistAvailability {
    std::shared_ptr<const ClusteredHistograms> ready;  // null while pending
    std::uint32_t taskId = 0;
    double fraction = 0.0;
    std::string message;
    bool failed = false;
    bool refused = false;  // with `failed`: the job queue was full, nothing started
};

class LhistStore final : public BackgroundTaskSource {
  public:
    explicit LhistStore(LhistStoreOptions options);
    ~LhistStore() override;  // cancels running jobs and waits for them
    LhistStore(const LhistStore&) = delete;
    LhistStore& operator=(const LhistStore&) = delete;

    // defaultServiceCacheDirectory("lhist").
    static std::filesystem::path defaultCacheDirectory();

    const LhistStoreOptions& options() const { return mOptions; }

    // Fails only for invalid parameters or volumes; a pending, cancelled,
    // failed or refused task is a successful answer with `ready` null.
    Result<LhistAvailability> request(const std::shared_ptr<const Volume>& volume,
                                      const LhistParameters& parameters, Requester requester = 0);
    std::string_view taskKind() const override { return "lhist preprocessing"; }
    std::optional<BackgroundTaskStatus> taskStatus(std::uint32_t taskId) const override;
    // `requester` stops waiting for task `taskId` (the job stops when no one
    // else waits) and declines its key until it asks for another. False
    // when it was not waiting for that task, or the task has ended.
    bool cancel(std::uint32_t taskId, Requester requester) override;
    // `requester` waits for nothing and declines nothing any more.
    void release(Requester requester) override;
    std::string cancelledMessage(std::uint32_t taskId) const override;

    struct Counters {
        int computed = 0;  // jobs that ran the preprocessing to the end
        int loadedFromDisk = 0;
        int rejectedFiles = 0;  // disk files found unusable (then recomputed)
        int started = 0;        // tasks started (disk or compute)
    };
    Counters counters() const;
    // Background stores: jobs queued and running now.
    BackgroundJobs::Counts jobCounts() const;

  private:
    struct Declined {
        std::string key;
        std::uint32_t taskId = 0;
    };
    std::shared_ptr<const ClusteredHistograms> findReady(const std::string& key);  // mMutex held
    // mMutex held: ready, declined by `requester`, or failed; else nullopt.
    std::optional<LhistAvailability> knownAnswer(const std::string& key, Requester requester);
    // mMutex held: the background job for `key`, joined or submitted.
    LhistAvailability startOrJoin(const std::string& key,
                                  const std::shared_ptr<const Volume>& volume,
                                  std::uint64_t fingerprint, const LhistParameters& parameters,
                                  Requester requester);
    // A job's body: produce(), exceptions recorded as failures.
    Status runJob(const std::string& key, const std::shared_ptr<const Volume>& volume,
                  std::uint64_t fingerprint, const LhistParameters& parameters,
                  JobControl& control);
    // The job's body: disk cache, else compute (then store).
    // In memory once it returns (failures among mFailed, unless cancelled).
    // `control`: the job's, in a background store; null in a synchronous
    // one, whose task id is `syncTaskId`.
    Result<std::shared_ptr<const ClusteredHistograms>> produce(
        const std::string& key, const std::shared_ptr<const Volume>& volume,
        std::uint64_t fingerprint, const LhistParameters& parameters, JobControl* control,
        std::uint32_t syncTaskId = 0);
    // mMutex held: `requester` now waits for `taskId` (0: nothing).
    void waitFor(Requester requester, std::uint32_t taskId);
    // mMutex held, both.
    void remember(const std::string& key, std::shared_ptr<const ClusteredHistograms> result);
    void rememberFailure(const std::string& key, std::uint32_t taskId, std::string message);
    std::uint64_t fingerprintOf(const std::shared_ptr<const Volume>& volume);

    LhistStoreOptions mOptions;
    mutable std::mutex mMutex;
    std::list<std::pair<std::string, std::shared_ptr<const ClusteredHistograms>>>
        mReady;                                                       // LRU, newest first
    std::list<std::pair<std::string, BackgroundTaskStatus>> mFailed;  // newest first, a few
    std::map<Requester, std::uint32_t> mWaiting;                      // requester -> task id
    std::map<Requester, Declined> mDeclined;                          // cancelled, per requester
    std::map<const Volume*, std::pair<std::weak_ptr<const Volume>, std::uint64_t>> mFingerprints;
    Counters mCounters;
    // Last: destroyed (stopped, workers joined) first, while the rest is
    // still there for the jobs that run until they notice.
    std::unique_ptr<BackgroundJobs> mJobs;  // background stores only
};

}  // namespace obscura
