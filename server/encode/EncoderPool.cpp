#include "obscura/encode/EncoderPool.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include <spdlog/spdlog.h>

namespace obscura {

namespace {

// Lowers the calling thread's CPU priority by `steps` nice levels. On Linux
// the nice value is per thread (sched(7)), and raising it needs no privilege.
void lowerThisThreadsPriority(int steps) {
    const auto thread = static_cast<id_t>(gettid());
    errno = 0;
    const int nice = getpriority(PRIO_PROCESS, thread);
    if (errno == 0 && setpriority(PRIO_PROCESS, thread, std::min(19, nice + steps)) != 0)
        spdlog::warn("encode: background worker keeps its priority: {}", std::strerror(errno));
}

}  // namespace

EncoderPool::EncoderPool(int workers) {
    workers = std::max(1, workers);
    mUrgentWorkers = workers == 1 ? 1 : std::max(1, workers / 2);
    mThreads.reserve(static_cast<std::size_t>(workers));
    for (int i = 0; i < workers; ++i) {
        const Lane lane = workers == 1         ? Lane::Any
                          : i < mUrgentWorkers ? Lane::Urgent
                                               : Lane::Background;
        mThreads.emplace_back([this, lane] { workerLoop(lane); });
    }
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
    mWake.notify_all();  // a worker of the job's lane (one of another would sleep on)
}

std::size_t EncoderPool::queued() const {
    std::lock_guard lock(mMutex);
    return mJobs.size();
}

int EncoderPool::pickJob(Lane lane) const {
    int best = -1;
    std::set<std::uint64_t> seen;  // sessions with an older job in the queue
    for (std::size_t i = 0; i < mJobs.size(); ++i) {
        const Job& job = mJobs[i];
        if (!seen.insert(job.session).second || mRunning.count(job.session) != 0) continue;
        const bool urgent = job.priority <= URGENT;
        if ((lane == Lane::Urgent && !urgent) || (lane == Lane::Background && urgent)) continue;
        if (best < 0 || job.priority < mJobs[static_cast<std::size_t>(best)].priority)
            best = static_cast<int>(i);  // the deque is in order: first found is oldest
    }
    return best;
}

void EncoderPool::workerLoop(Lane lane) {
    if (lane == Lane::Background) lowerThisThreadsPriority(BACKGROUND_NICE);
    FrameEncoder encoder;
    std::unique_lock lock(mMutex);
    while (true) {
        int index = -1;
        // Stopping, the queue still drains (each job delivers or drops its
        // frame); a worker leaves once nothing is left it could run.
        mWake.wait(lock, [&] {
            index = pickJob(lane);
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
