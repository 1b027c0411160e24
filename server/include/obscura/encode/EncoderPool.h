#pragma once
// N encode workers shared by all sessions, so one session's large PNG never
// delays another session's JPEG. Each worker owns its FrameEncoder. A
// session's jobs run one at a time and in the order submitted (its frames
// must reach it in order); across sessions the job with the best priority
// runs first (lower first: the scheduler's WorkKind order puts interactive
// frames first), the oldest first within a priority.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include "obscura/encode/FrameEncoder.h"

namespace obscura {

class EncoderPool {
  public:
    // Must not throw (an exception is logged and dropped, the worker lives on).
    using Work = std::function<void(FrameEncoder&)>;

    explicit EncoderPool(int workers);
    ~EncoderPool();
    EncoderPool(const EncoderPool&) = delete;
    EncoderPool& operator=(const EncoderPool&) = delete;

    // Runs the jobs already queued, then joins the workers; later submits
    // are dropped.
    void stop();

    void submit(std::uint64_t session, int priority, Work work);
    int workers() const { return static_cast<int>(mThreads.size()); }
    std::size_t queued() const;

    // A sensible default for this host: half the cores, 2 to 8.
    static int defaultWorkers();

  private:
    struct Job {
        std::uint64_t session = 0;
        int priority = 0;
        std::uint64_t order = 0;
        Work work;
    };
    void workerLoop();
    // mMutex held: the index of the job to run next, or -1.
    int pickJob() const;

    mutable std::mutex mMutex;
    std::condition_variable mWake;
    std::deque<Job> mJobs;
    std::set<std::uint64_t> mRunning;  // sessions with a job running
    std::uint64_t mNextOrder = 0;
    bool mStopping = false;
    std::vector<std::thread> mThreads;
};

}  // namespace obscura
