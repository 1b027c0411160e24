#pragma once
// Where the lhist method gets its preprocessing from: one store per process
// (the server's render service, or each CLI run), thread-safe. A request for
// a (volume, parameters) pair is answered from a small in-memory LRU, else
// from the disk cache, else by computing it: at once in the caller's thread
// (synchronous stores: CLI tools, tests) or in a background thread while the
// caller gets the task's progress (the server). However many sessions ask,
// one job runs per key and all of them share its result.
//
// A task that is cancelled (cancel_task) or fails stays recorded as such:
// later requests for the same key get `failed` with the reason rather than
// a silent restart; other parameters start a new task. A job whose sessions
// all went away runs on and lands in the caches, for the next session.
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "obscura/render/RenderContext.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "render/lhist/ClusteredHistograms.h"
#include "render/lhist/LhistPreprocess.h"

namespace obscura {

struct LhistStoreOptions {
    std::filesystem::path cacheDirectory;  // empty: no disk cache
    bool background = false;
    std::size_t memoryEntries = 4;  // results kept in memory (LRU)
    int threads = 0;                // per job; 0 = all cores
    bool logProgress = false;       // progress lines on stderr
};

struct LhistTaskStatus {
    enum class State { Running, Done, Failed, Cancelled };
    State state = State::Running;
    std::uint32_t taskId = 0;
    double fraction = 0.0;
    std::string message;  // stage while running, the reason once failed
};

class LhistStore {
  public:
    explicit LhistStore(LhistStoreOptions options);
    ~LhistStore();  // cancels running jobs and waits for them
    LhistStore(const LhistStore&) = delete;
    LhistStore& operator=(const LhistStore&) = delete;

    // $XDG_CACHE_HOME/obscura/lhist, else ~/.cache/obscura/lhist, else
    // empty (no disk cache).
    static std::filesystem::path defaultCacheDirectory();

    const LhistStoreOptions& options() const { return mOptions; }

    // Fails only for invalid parameters or volumes; a pending, cancelled or
    // failed task is a successful answer with `ready` null.
    Result<LhistAvailability> request(const std::shared_ptr<const Volume>& volume,
                                      const LhistParameters& parameters);
    std::optional<LhistTaskStatus> task(std::uint32_t taskId) const;
    // True when the task was running (it stops soon after).
    bool cancel(std::uint32_t taskId);

    struct Counters {
        int computed = 0;  // jobs that ran the preprocessing to the end
        int loadedFromDisk = 0;
        int rejectedFiles = 0;  // disk files found unusable (then recomputed)
        int started = 0;        // tasks started (disk or compute)
    };
    Counters counters() const;

  private:
    struct Task;
    std::shared_ptr<const ClusteredHistograms> findReady(const std::string& key);  // mMutex held
    void runTask(const std::shared_ptr<Task>& task);
    void remember(const std::string& key, std::shared_ptr<const ClusteredHistograms> result);
    std::uint64_t fingerprintOf(const std::shared_ptr<const Volume>& volume);

    LhistStoreOptions mOptions;
    mutable std::mutex mMutex;
    std::map<std::string, std::shared_ptr<Task>> mTasksByKey;  // running, failed, cancelled
    std::map<std::uint32_t, std::shared_ptr<Task>> mTasksById;
    std::list<std::pair<std::string, std::shared_ptr<const ClusteredHistograms>>>
        mReady;  // LRU, newest first
    std::map<const Volume*, std::pair<std::weak_ptr<const Volume>, std::uint64_t>> mFingerprints;
    std::list<std::thread> mThreads;
    Counters mCounters;
};

}  // namespace obscura
