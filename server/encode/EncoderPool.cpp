#include "obscura/encode/EncoderPool.h"

#include <algorithm>

#include <spdlog/spdlog.h>

namespace obscura {

EncoderPool::EncoderPool(int workers) {
    workers = std::max(1, workers);
    mThreads.reserve(static_cast<std::size_t>(workers));
    for (int i = 0; i < workers; ++i) mThreads.emplace_back([this] { workerLoop(); });
}

EncoderPool::~EncoderPool() {
    stop();
}

int EncoderPool::defaultWorkers() {
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency() / 2, 2u, 8u));
}

void EncoderPool::stop() {
    {
        std::lock_guard lock(mMutex);
        mStopping = true;
    }
    mWake.notify_all();
    for (auto& thread : mThreads)
        if (thread.joinable()) thread.join();
}

void EncoderPool::submit(std::uint64_t session, int priority, Work work) {
    {
        std::lock_guard lock(mMutex);
        if (mStopping) return;
        mJobs.push_back({session, priority, mNextOrder++, std::move(work)});
    }
    mWake.notify_one();
}

std::size_t EncoderPool::queued() const {
    std::lock_guard lock(mMutex);
    return mJobs.size();
}

int EncoderPool::pickJob() const {
    int best = -1;
    std::set<std::uint64_t> seen;  // sessions with an older job in the queue
    for (std::size_t i = 0; i < mJobs.size(); ++i) {
        const Job& job = mJobs[i];
        if (!seen.insert(job.session).second || mRunning.count(job.session) != 0) continue;
        if (best < 0 || job.priority < mJobs[static_cast<std::size_t>(best)].priority)
            best = static_cast<int>(i);  // the deque is in order: first found is oldest
    }
    return best;
}

void EncoderPool::workerLoop() {
    FrameEncoder encoder;
    std::unique_lock lock(mMutex);
    while (true) {
        int index = -1;
        // Stopping, the queue still drains (each job delivers or drops its
        // frame); a worker leaves once nothing is left it could run.
        mWake.wait(lock, [&] {
            index = pickJob();
            return index >= 0 || (mStopping && mJobs.empty());
        });
        if (index < 0) break;
        Job job = std::move(mJobs[static_cast<std::size_t>(index)]);
        mJobs.erase(mJobs.begin() + index);
        mRunning.insert(job.session);
        lock.unlock();
        try {
            job.work(encoder);
        } catch (const std::exception& e) {
            spdlog::error("encode: {}", e.what());
        } catch (...) {
            spdlog::error("encode: unknown exception");
        }
        job.work = nullptr;  // captured frames go before the lock is taken
        lock.lock();
        mRunning.erase(job.session);
        // A job of this session may have been waiting for this one.
        mWake.notify_all();
    }
}

}  // namespace obscura
