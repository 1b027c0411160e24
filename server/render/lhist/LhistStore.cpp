#include "render/lhist/LhistStore.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "obscura/render/Scene.h"
#include "obscura/util/TaskId.h"
#include "render/lhist/LhistCache.h"

namespace obscura {

struct LhistStore::Task {
    std::uint32_t id = 0;
    std::string key;
    std::shared_ptr<const Volume> volume;  // kept alive while the job runs
    std::uint64_t fingerprint = 0;
    LhistParameters parameters;
    CancelToken cancel;
    // Guarded by the store's mutex.
    LhistTaskStatus status;
    std::thread::id thread;
};

LhistStore::LhistStore(LhistStoreOptions options) : mOptions(std::move(options)) {}

LhistStore::~LhistStore() {
    std::list<std::thread> threads;
    {
        std::lock_guard lock(mMutex);
        for (auto& [id, task] : mTasksById)
            if (task->status.state == LhistTaskStatus::State::Running) task->cancel.cancel();
        threads.swap(mThreads);
    }
    for (std::thread& t : threads)
        if (t.joinable()) t.join();
}

std::filesystem::path LhistStore::defaultCacheDirectory() {
    if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg != nullptr && *xdg != '\0')
        return std::filesystem::path(xdg) / "obscura" / "lhist";
    if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0')
        return std::filesystem::path(home) / ".cache" / "obscura" / "lhist";
    return {};
}

std::uint64_t LhistStore::fingerprintOf(const std::shared_ptr<const Volume>& volume) {
    // mMutex held. Hashing samples up to 1 MB, so it is remembered per volume.
    auto it = mFingerprints.find(volume.get());
    if (it != mFingerprints.end() && it->second.first.lock() == volume) return it->second.second;
    for (auto i = mFingerprints.begin(); i != mFingerprints.end();)
        i = i->second.first.expired() ? mFingerprints.erase(i) : std::next(i);
    const std::uint64_t fingerprint = volumeFingerprint(*volume);
    mFingerprints[volume.get()] = {volume, fingerprint};
    return fingerprint;
}

std::shared_ptr<const ClusteredHistograms> LhistStore::findReady(const std::string& key) {
    for (auto it = mReady.begin(); it != mReady.end(); ++it)
        if (it->first == key) {
            mReady.splice(mReady.begin(), mReady, it);
            return mReady.front().second;
        }
    return nullptr;
}

void LhistStore::remember(const std::string& key,
                          std::shared_ptr<const ClusteredHistograms> result) {
    // mMutex held.
    for (auto it = mReady.begin(); it != mReady.end(); ++it)
        if (it->first == key) {
            mReady.erase(it);
            break;
        }
    mReady.emplace_front(key, std::move(result));
    while (mReady.size() > std::max<std::size_t>(1, mOptions.memoryEntries)) mReady.pop_back();
}

Result<LhistAvailability> LhistStore::request(const std::shared_ptr<const Volume>& volume,
                                              const LhistParameters& parameters) {
    if (!volume || volume->voxelCount() == 0) return makeError("LhistStore::request(): no volume");
    if (Status s = parameters.validate(); !s) return s.error();
    std::shared_ptr<Task> task;
    {
        std::lock_guard lock(mMutex);
        const std::uint64_t fingerprint = fingerprintOf(volume);
        char prefix[40];
        std::snprintf(prefix, sizeof prefix, "%016llx-",
                      static_cast<unsigned long long>(fingerprint));
        const std::string key = prefix + parameters.cacheKey();
        LhistAvailability answer;
        if (auto ready = findReady(key)) {
            answer.ready = std::move(ready);
            answer.fraction = 1.0;
            return answer;
        }
        if (auto it = mTasksByKey.find(key); it != mTasksByKey.end()) {
            const LhistTaskStatus& s = it->second->status;
            answer.taskId = s.taskId;
            answer.fraction = s.fraction;
            answer.message = s.message;
            answer.failed = s.state != LhistTaskStatus::State::Running;
            return answer;
        }
        task = std::make_shared<Task>();
        task->id = nextTaskId();
        task->key = key;
        task->volume = volume;
        task->fingerprint = fingerprint;
        task->parameters = parameters;
        task->status.taskId = task->id;
        task->status.message = "starting";
        mTasksByKey[key] = task;
        mTasksById[task->id] = task;
        ++mCounters.started;
        // Forget old finished tasks (their ids then answer not_found).
        while (mTasksById.size() > 256) {
            auto oldest = mTasksById.begin();
            if (oldest->second->status.state == LhistTaskStatus::State::Running) break;
            mTasksById.erase(oldest);
        }
        if (mOptions.background) {
            mThreads.emplace_back([this, task] { runTask(task); });
            answer.taskId = task->id;
            answer.message = task->status.message;
            return answer;
        }
    }
    runTask(task);
    std::lock_guard lock(mMutex);
    LhistAvailability answer;
    answer.taskId = task->id;
    answer.fraction = task->status.fraction;
    answer.message = task->status.message;
    if (task->status.state == LhistTaskStatus::State::Done) {
        answer.ready = findReady(task->key);
    } else {
        answer.failed = true;
    }
    return answer;
}

void LhistStore::runTask(const std::shared_ptr<Task>& task) {
    using Clock = std::chrono::steady_clock;
    Clock::time_point lastLog{};
    auto setProgress = [&](double fraction, std::string_view stage) {
        {
            std::lock_guard lock(mMutex);
            task->status.fraction = fraction;
            task->status.message = std::string(stage);
        }
        if (mOptions.logProgress && Clock::now() - lastLog > std::chrono::milliseconds(500)) {
            lastLog = Clock::now();
            std::fprintf(stderr, "lhist: task %u %s %3.0f%%\n", task->id,
                         std::string(stage).c_str(), 100.0 * fraction);
        }
    };
    auto finish = [&](LhistTaskStatus::State state, std::string message,
                      std::shared_ptr<const ClusteredHistograms> result) {
        std::lock_guard lock(mMutex);
        task->status.state = state;
        task->status.message = std::move(message);
        if (state == LhistTaskStatus::State::Done) {
            task->status.fraction = 1.0;
            remember(task->key, std::move(result));
            mTasksByKey.erase(task->key);
        }
        task->volume.reset();
    };

    std::optional<LhistCache> disk;
    if (!mOptions.cacheDirectory.empty()) disk.emplace(mOptions.cacheDirectory);
    if (disk) {
        setProgress(0.0, "reading cache");
        auto loaded = disk->load(task->fingerprint, task->parameters, task->volume->dims);
        if (loaded) {
            {
                std::lock_guard lock(mMutex);
                ++mCounters.loadedFromDisk;
            }
            finish(LhistTaskStatus::State::Done, "loaded from cache", std::move(*loaded));
            return;
        }
        if (loaded.message().find("not cached") == std::string::npos) {
            std::fprintf(stderr, "lhist: warning: %s; recomputing\n", loaded.message().c_str());
            std::lock_guard lock(mMutex);
            ++mCounters.rejectedFiles;
        }
    }
    const auto start = Clock::now();
    auto computed = computeClusteredHistograms(*task->volume, task->parameters, setProgress,
                                               &task->cancel, nullptr, mOptions.threads);
    if (!computed) {
        const bool cancelled = task->cancel.cancelled();
        finish(cancelled ? LhistTaskStatus::State::Cancelled : LhistTaskStatus::State::Failed,
               cancelled ? "lhist preprocessing (task " + std::to_string(task->id) +
                               ") was cancelled; change an lhist parameter to start it again"
                         : "lhist preprocessing failed: " + computed.message(),
               nullptr);
        return;
    }
    {
        std::lock_guard lock(mMutex);
        ++mCounters.computed;
    }
    if (disk) {
        setProgress(0.99, "writing cache");
        if (Status s = disk->store(task->fingerprint, task->parameters, **computed); !s)
            std::fprintf(stderr, "lhist: warning: %s (result kept in memory only)\n",
                         s.message().c_str());
    }
    if (mOptions.logProgress)
        std::fprintf(stderr, "lhist: task %u done in %.2f s\n", task->id,
                     std::chrono::duration<double>(Clock::now() - start).count());
    finish(LhistTaskStatus::State::Done, "done", std::move(*computed));
}

std::optional<LhistTaskStatus> LhistStore::task(std::uint32_t taskId) const {
    std::lock_guard lock(mMutex);
    auto it = mTasksById.find(taskId);
    if (it == mTasksById.end()) return std::nullopt;
    return it->second->status;
}

bool LhistStore::cancel(std::uint32_t taskId) {
    std::lock_guard lock(mMutex);
    auto it = mTasksById.find(taskId);
    if (it == mTasksById.end() || it->second->status.state != LhistTaskStatus::State::Running)
        return false;
    it->second->cancel.cancel();
    return true;
}

LhistStore::Counters LhistStore::counters() const {
    std::lock_guard lock(mMutex);
    return mCounters;
}

}  // namespace obscura
