#include "render/lhist/LhistStore.h"

#include <chrono>
#include <cstdio>
#include <exception>

#include "obscura/render/Scene.h"
#include "obscura/util/TaskId.h"
#include "render/lhist/LhistCache.h"

namespace obscura {

namespace {

constexpr std::size_t FAILURES_KEPT = 16;

std::string cancelledText(std::uint32_t taskId) {
    return "lhist preprocessing (task " + std::to_string(taskId) +
           ") was cancelled; change an lhist parameter (or the method) to start it again";
}

BackgroundTaskStatus toTaskStatus(const JobStatus& job) {
    BackgroundTaskStatus status;
    status.taskId = job.id;
    status.fraction = job.fraction;
    status.message = job.message;
    switch (job.state) {
        case JobStatus::State::Queued:
            status.message = "waiting for a background worker";
            break;
        case JobStatus::State::Running:
            break;
        case JobStatus::State::Done:
            status.state = BackgroundTaskState::Done;
            break;
        case JobStatus::State::Failed:
            status.state = BackgroundTaskState::Failed;
            break;
        case JobStatus::State::Cancelled:
            status.state = BackgroundTaskState::Cancelled;
            status.message = cancelledText(job.id);
            break;
    }
    return status;
}

}  // namespace

std::string LhistStore::cancelledMessage(std::uint32_t taskId) const {
    return cancelledText(taskId);
}

LhistStore::LhistStore(LhistStoreOptions options) : mOptions(std::move(options)) {
    if (mOptions.background) mJobs = std::make_unique<BackgroundJobs>(mOptions.jobs);
}

LhistStore::~LhistStore() {
    // The jobs call back into this store: stop them while it is whole.
    if (mJobs) mJobs->stop();
}

std::filesystem::path LhistStore::defaultCacheDirectory() {
    return defaultServiceCacheDirectory("lhist");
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

void LhistStore::rememberFailure(const std::string& key, std::uint32_t taskId,
                                 std::string message) {
    // mMutex held.
    std::erase_if(mFailed, [&](const auto& entry) { return entry.first == key; });
    BackgroundTaskStatus status;
    status.state = BackgroundTaskState::Failed;
    status.taskId = taskId;
    status.message = std::move(message);
    mFailed.emplace_front(key, std::move(status));
    while (mFailed.size() > FAILURES_KEPT) mFailed.pop_back();
}

void LhistStore::waitFor(Requester requester, std::uint32_t taskId) {
    // mMutex held. One job per requester: the one its latest request named.
    auto it = mWaiting.find(requester);
    if (it != mWaiting.end() && it->second == taskId) return;
    if (it != mWaiting.end()) {
        if (mJobs) mJobs->release(it->second, requester);
        mWaiting.erase(it);
    }
    if (taskId != 0) mWaiting[requester] = taskId;
}

Result<LhistAvailability> LhistStore::request(const std::shared_ptr<const Volume>& volume,
                                              const LhistParameters& parameters,
                                              Requester requester) {
    if (!volume || volume->voxelCount() == 0) return makeError("LhistStore::request(): no volume");
    if (Status s = parameters.validate(); !s) return s.error();
    std::uint64_t fingerprint = 0;
    std::string key;
    {
        std::lock_guard lock(mMutex);
        fingerprint = fingerprintOf(volume);
        char prefix[40];
        std::snprintf(prefix, sizeof prefix, "%016llx-",
                      static_cast<unsigned long long>(fingerprint));
        key = prefix + parameters.cacheKey();
        if (auto known = knownAnswer(key, requester)) return *known;
        if (mJobs) return startOrJoin(key, volume, fingerprint, parameters, requester);
    }
    // A synchronous store computes in the caller's thread.
    const std::uint32_t taskId = nextTaskId();
    auto result = produce(key, volume, fingerprint, parameters, nullptr, taskId);
    LhistAvailability answer;
    answer.taskId = taskId;
    if (result) {
        answer.ready = std::move(*result);
        answer.fraction = 1.0;
        answer.message = "done";
    } else {
        answer.failed = true;
        answer.message = result.message();
    }
    return answer;
}

std::optional<LhistAvailability> LhistStore::knownAnswer(const std::string& key,
                                                         Requester requester) {
    // mMutex held.
    LhistAvailability answer;
    if (auto ready = findReady(key)) {
        waitFor(requester, 0);
        answer.ready = std::move(ready);
        answer.fraction = 1.0;
        return answer;
    }
    auto failedAs = [&](const BackgroundTaskStatus& s) {
        waitFor(requester, 0);
        answer.taskId = s.taskId;
        answer.fraction = s.fraction;
        answer.message = s.message;
        answer.failed = true;
        return answer;
    };
    if (auto d = mDeclined.find(requester); d != mDeclined.end()) {
        if (d->second.key == key) {
            BackgroundTaskStatus s;
            s.taskId = d->second.taskId;
            s.message = cancelledMessage(d->second.taskId);
            return failedAs(s);
        }
        mDeclined.erase(d);  // it asked for something else since
    }
    for (const auto& [failedKey, status] : mFailed)
        if (failedKey == key) return failedAs(status);
    return std::nullopt;
}

LhistAvailability LhistStore::startOrJoin(const std::string& key,
                                          const std::shared_ptr<const Volume>& volume,
                                          std::uint64_t fingerprint,
                                          const LhistParameters& parameters, Requester requester) {
    // mMutex held.
    LhistAvailability answer;
    auto pending = [&](const JobStatus& job) {
        answer.taskId = job.id;
        answer.fraction = job.fraction;
        answer.message = toTaskStatus(job).message;
        return answer;
    };
    // Still waiting for this key's job: nothing to submit.
    if (auto w = mWaiting.find(requester); w != mWaiting.end())
        if (auto job = mJobs->status(w->second); job && !job->finished() && job->key == key)
            return pending(*job);
    waitFor(requester, 0);  // before submitting: its old job's place may be needed
    auto id = mJobs->submit(key, requester,
                            [this, key, volume, fingerprint, parameters](JobControl& control) {
                                return runJob(key, volume, fingerprint, parameters, control);
                            });
    if (!id) {
        answer.failed = true;
        answer.refused = true;
        answer.message = "lhist preprocessing not started: " + id.message();
        return answer;
    }
    waitFor(requester, *id);
    if (auto job = mJobs->status(*id)) return pending(*job);
    answer.taskId = *id;
    return answer;
}

Status LhistStore::runJob(const std::string& key, const std::shared_ptr<const Volume>& volume,
                          std::uint64_t fingerprint, const LhistParameters& parameters,
                          JobControl& control) {
    try {
        auto result = produce(key, volume, fingerprint, parameters, &control);
        if (!result) return result.error();
        return {};
    } catch (const std::exception& e) {
        // Out of memory, typically: recorded, as it would fail again.
        std::string message = std::string("lhist preprocessing failed: ") + e.what();
        std::lock_guard lock(mMutex);
        rememberFailure(key, control.id(), message);
        return makeError(std::move(message));
    }
}

Result<std::shared_ptr<const ClusteredHistograms>> LhistStore::produce(
    const std::string& key, const std::shared_ptr<const Volume>& volume, std::uint64_t fingerprint,
    const LhistParameters& parameters, JobControl* control, std::uint32_t syncTaskId) {
    using Clock = std::chrono::steady_clock;
    const std::uint32_t taskId = control != nullptr ? control->id() : syncTaskId;
    {
        std::lock_guard lock(mMutex);
        ++mCounters.started;
    }
    Clock::time_point lastLog{};
    auto setProgress = [&](double fraction, std::string_view stage) {
        if (control != nullptr) control->progress(fraction, stage);
        if (mOptions.logProgress && Clock::now() - lastLog > std::chrono::milliseconds(500)) {
            lastLog = Clock::now();
            std::fprintf(stderr, "lhist: task %u %s %3.0f%%\n", taskId, std::string(stage).c_str(),
                         100.0 * fraction);
        }
    };
    auto keep = [&](std::shared_ptr<const ClusteredHistograms> result) {
        std::lock_guard lock(mMutex);
        remember(key, result);
        return result;
    };

    std::optional<LhistCache> disk;
    if (!mOptions.cacheDirectory.empty())
        disk.emplace(mOptions.cacheDirectory, mOptions.cacheMaxBytes);
    if (disk) {
        setProgress(0.0, "reading cache");
        auto loaded = disk->load(fingerprint, parameters, volume->dims);
        if (loaded) {
            {
                std::lock_guard lock(mMutex);
                ++mCounters.loadedFromDisk;
            }
            return keep(std::move(*loaded));
        }
        if (loaded.message().find("not cached") == std::string::npos) {
            std::fprintf(stderr, "lhist: warning: %s; recomputing\n", loaded.message().c_str());
            std::lock_guard lock(mMutex);
            ++mCounters.rejectedFiles;
        }
    }
    const auto start = Clock::now();
    const CancelToken* cancel = control != nullptr ? &control->cancelToken() : nullptr;
    auto computed = computeClusteredHistograms(*volume, parameters, setProgress, cancel, nullptr,
                                               mOptions.threads);
    if (!computed) {
        if (cancel != nullptr && cancel->cancelled()) return makeError(cancelledMessage(taskId));
        std::string message = "lhist preprocessing failed: " + computed.message();
        std::lock_guard lock(mMutex);
        rememberFailure(key, taskId, message);
        return makeError(std::move(message));
    }
    {
        std::lock_guard lock(mMutex);
        ++mCounters.computed;
    }
    if (disk) {
        setProgress(0.99, "writing cache");
        if (Status s = disk->store(fingerprint, parameters, **computed); !s)
            std::fprintf(stderr, "lhist: warning: %s (result kept in memory only)\n",
                         s.message().c_str());
    }
    if (mOptions.logProgress)
        std::fprintf(stderr, "lhist: task %u done in %.2f s\n", taskId,
                     std::chrono::duration<double>(Clock::now() - start).count());
    return keep(std::move(*computed));
}

std::optional<BackgroundTaskStatus> LhistStore::taskStatus(std::uint32_t taskId) const {
    std::lock_guard lock(mMutex);
    if (mJobs)
        if (auto job = mJobs->status(taskId)) return toTaskStatus(*job);
    for (const auto& [key, status] : mFailed)
        if (status.taskId == taskId) return status;
    return std::nullopt;
}

bool LhistStore::cancel(std::uint32_t taskId, Requester requester) {
    std::lock_guard lock(mMutex);
    auto w = mWaiting.find(requester);
    if (!mJobs || w == mWaiting.end() || w->second != taskId) return false;
    const auto job = mJobs->status(taskId);
    if (!job || job->finished()) return false;
    waitFor(requester, 0);
    mDeclined[requester] = {job->key, taskId};
    return true;
}

void LhistStore::release(Requester requester) {
    std::lock_guard lock(mMutex);
    waitFor(requester, 0);
    mDeclined.erase(requester);
}

LhistStore::Counters LhistStore::counters() const {
    std::lock_guard lock(mMutex);
    return mCounters;
}

BackgroundJobs::Counts LhistStore::jobCounts() const {
    return mJobs ? mJobs->counts() : BackgroundJobs::Counts{};
}

}  // namespace obscura
