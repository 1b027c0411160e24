#include "obscura/util/BackgroundJobs.h"

#include <algorithm>
#include <exception>
#include <new>

#include "obscura/util/TaskId.h"

namespace obscura {

struct BackgroundJob {
    BackgroundJobs::Work work;  // released once the job has run
    CancelToken cancel;
    // Guarded by the runner's mutex.
    JobStatus status;
    std::set<BackgroundJobs::Owner> owners;
};

std::uint32_t JobControl::id() const {
    return mJob.status.id;  // set before the job runs, never changed
}

const CancelToken& JobControl::cancelToken() const {
    return mJob.cancel;
}

void JobControl::progress(double fraction, std::string_view stage) {
    std::lock_guard lock(mJobs.mMutex);
    mJob.status.fraction = std::clamp(fraction, 0.0, 1.0);
    mJob.status.message = std::string(stage);
}

BackgroundJobs::BackgroundJobs(BackgroundJobsOptions options) : mOptions(std::move(options)) {
    mOptions.workers = std::max(1, mOptions.workers);
    mWorkers.reserve(static_cast<std::size_t>(mOptions.workers));
    for (int i = 0; i < mOptions.workers; ++i) mWorkers.emplace_back([this] { workerLoop(); });
}

BackgroundJobs::~BackgroundJobs() {
    stop();
}

void BackgroundJobs::stop() {
    {
        std::lock_guard lock(mMutex);
        mStopping = true;
        while (!mQueue.empty()) {
            std::shared_ptr<Job> job = mQueue.front();
            dropQueued(job);
        }
        for (auto& [key, job] : mActiveByKey) job->cancel.cancel();
        countsChanged();
    }
    mWorkAvailable.notify_all();
    for (std::thread& worker : mWorkers)
        if (worker.joinable()) worker.join();
    mWorkers.clear();
}

Result<std::uint32_t> BackgroundJobs::submit(const std::string& key, Owner owner, Work work) {
    std::lock_guard lock(mMutex);
    if (mStopping) return makeError("BackgroundJobs::submit(): shutting down");
    if (auto it = mActiveByKey.find(key); it != mActiveByKey.end()) {
        it->second->owners.insert(owner);
        it->second->status.interested = it->second->owners.size();
        return it->second->status.id;
    }
    const std::size_t capacity = static_cast<std::size_t>(mOptions.workers) + mOptions.maxQueued;
    if (mQueue.size() + mRunning >= capacity)
        return makeError("BackgroundJobs::submit(): " + std::to_string(mRunning) + " running and " +
                         std::to_string(mQueue.size()) + " queued jobs are the limit (" +
                         std::to_string(mOptions.workers) + " workers, " +
                         std::to_string(mOptions.maxQueued) + " queued); try again later");
    auto job = std::make_shared<Job>();
    job->work = std::move(work);
    job->owners.insert(owner);
    job->status.id = nextTaskId();
    job->status.key = key;
    job->status.message = "queued";
    job->status.interested = 1;
    mActiveByKey[key] = job;
    mJobsById[job->status.id] = job;
    mQueue.push_back(job);
    countsChanged();
    mWorkAvailable.notify_one();
    return job->status.id;
}

bool BackgroundJobs::release(std::uint32_t id, Owner owner) {
    std::lock_guard lock(mMutex);
    auto it = mJobsById.find(id);
    if (it == mJobsById.end()) return false;
    const std::shared_ptr<Job> job = it->second;
    if (job->status.finished() || job->owners.erase(owner) == 0) return false;
    job->status.interested = job->owners.size();
    if (!job->owners.empty()) return true;
    if (job->status.state == JobStatus::State::Queued) {
        dropQueued(job);
        countsChanged();
    } else {
        // It ends Cancelled (unless it completes anyway) once it notices;
        // meanwhile its key is free, so a new request starts a new job
        // rather than joining one that is stopping.
        job->cancel.cancel();
        forgetKey(*job);
    }
    return true;
}

void BackgroundJobs::releaseAll(Owner owner) {
    std::vector<std::uint32_t> ids;
    {
        std::lock_guard lock(mMutex);
        for (const auto& [key, job] : mActiveByKey)
            if (job->owners.count(owner) != 0) ids.push_back(job->status.id);
    }
    for (std::uint32_t id : ids) release(id, owner);
}

std::optional<JobStatus> BackgroundJobs::status(std::uint32_t id) const {
    std::lock_guard lock(mMutex);
    auto it = mJobsById.find(id);
    if (it == mJobsById.end()) return std::nullopt;
    return it->second->status;
}

bool BackgroundJobs::waitFinished(std::uint32_t id, std::chrono::milliseconds timeout) const {
    std::unique_lock lock(mMutex);
    return mJobFinished.wait_for(lock, timeout, [&] {
        auto it = mJobsById.find(id);
        return it == mJobsById.end() || it->second->status.finished();
    });
}

BackgroundJobs::Counts BackgroundJobs::counts() const {
    std::lock_guard lock(mMutex);
    return {mQueue.size(), mRunning};
}

void BackgroundJobs::workerLoop() {
    std::unique_lock lock(mMutex);
    while (true) {
        mWorkAvailable.wait(lock, [&] { return mStopping || !mQueue.empty(); });
        if (mQueue.empty()) return;  // stopping
        std::shared_ptr<Job> job = std::move(mQueue.front());
        mQueue.pop_front();
        job->status.state = JobStatus::State::Running;
        job->status.message = "starting";
        ++mRunning;
        countsChanged();
        lock.unlock();
        runJob(job);
        lock.lock();
    }
}

void BackgroundJobs::runJob(const std::shared_ptr<Job>& job) {
    // Any exception becomes the job's failure: one bad job must not take
    // the worker (and with it std::terminate, the server) down.
    JobControl control(*this, *job);
    Status result;
    try {
        result = job->work(control);
    } catch (const std::bad_alloc&) {
        result = makeError("out of memory");
    } catch (const std::exception& e) {
        result = makeError(std::string("exception: ") + e.what());
    } catch (...) {
        result = makeError("unknown exception");
    }
    if (result)
        finish(job, JobStatus::State::Done, "done");
    else if (job->cancel.cancelled())
        finish(job, JobStatus::State::Cancelled, result.message());
    else
        finish(job, JobStatus::State::Failed, result.message());
}

void BackgroundJobs::finish(const std::shared_ptr<Job>& job, JobStatus::State state,
                            std::string message) {
    Work done;  // destroyed after the lock: it may own large inputs
    {
        std::lock_guard lock(mMutex);
        done = std::move(job->work);
        job->status.state = state;
        job->status.message = std::move(message);
        if (state == JobStatus::State::Done) job->status.fraction = 1.0;
        --mRunning;
        recordFinished(job);
        countsChanged();
    }
    mJobFinished.notify_all();
    if (!mOptions.onFinished) return;
    try {
        mOptions.onFinished(job->status.id);  // the id never changes: no lock
    } catch (...) {
        // A listener's failure must not take the worker down; it still polls.
    }
}

void BackgroundJobs::dropQueued(const std::shared_ptr<Job>& job) {
    std::erase(mQueue, job);
    job->status.state = JobStatus::State::Cancelled;
    job->status.message = "cancelled before it started";
    job->work = nullptr;
    recordFinished(job);
    mJobFinished.notify_all();
}

void BackgroundJobs::recordFinished(const std::shared_ptr<Job>& job) {
    job->owners.clear();
    job->status.interested = 0;
    forgetKey(*job);
    mFinishedOrder.push_back(job->status.id);
    while (mFinishedOrder.size() > mOptions.keepFinished) {
        mJobsById.erase(mFinishedOrder.front());
        mFinishedOrder.pop_front();
    }
}

void BackgroundJobs::forgetKey(const Job& job) {
    auto it = mActiveByKey.find(job.status.key);
    if (it != mActiveByKey.end() && it->second.get() == &job) mActiveByKey.erase(it);
}

void BackgroundJobs::countsChanged() {
    if (mOptions.onCountsChanged) mOptions.onCountsChanged(mQueue.size(), mRunning);
}

}  // namespace obscura
