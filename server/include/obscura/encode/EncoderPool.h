#pragma once
// N encode workers shared by all sessions, so one session's large PNG never
// delays another session's JPEG. Each worker owns its FrameEncoder. A
// session's jobs run one at a time and in the order submitted (its frames
// must reach it in order); across sessions the job with the best priority
// runs first (lower first: the scheduler's WorkKind order puts interactive
// frames first), the oldest first within a priority.
//
// With two workers or more the pool is split: urgent workers (half, at
// least one) run only urgent jobs (priority 0: interactive frames), the
// others only the rest (final frames, stills, refinement passes: PNGs of up
// to 67 MP that take seconds). So a user who moves never waits behind
// another's large still in the queue; and the background workers run at a
// lower CPU priority (nice +10 relative to the server's: on Linux a thread's own), so that on a
// host whose cores also rasterise (llvmpipe) they take the time that interactive rendering and
// encoding leave.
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

    static constexpr int URGENT = 0;            // the priority of urgent jobs
    static constexpr int BACKGROUND_NICE = 10;  // added to background workers' nice value

    explicit EncoderPool(int workers);
    ~EncoderPool();
    EncoderPool(const EncoderPool&) = delete;
    EncoderPool& operator=(const EncoderPool&) = delete;

    // Runs the jobs already queued, then joins the workers; later submits
    // are dropped.
    void stop();

    void submit(std::uint64_t session, int priority, Work work);
    int workers() const { return static_cast<int>(mThreads.size()); }
    // Workers that run only urgent jobs (all of them with one worker).
    int urgentWorkers() const { return mUrgentWorkers; }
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
    enum class Lane { Any, Urgent, Background };
    void workerLoop(Lane lane);
    // mMutex held: the index of the job a worker of `lane` runs next, or -1.
    int pickJob(Lane lane) const;

    mutable std::mutex mMutex;
    std::condition_variable mWake;
    std::deque<Job> mJobs;
    std::set<std::uint64_t> mRunning;  // sessions with a job running
    std::uint64_t mNextOrder = 0;
    bool mStopping = false;
    int mUrgentWorkers = 0;
    std::vector<std::thread> mThreads;
};

}  // namespace obscura
