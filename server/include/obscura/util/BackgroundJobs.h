#pragma once
// Long CPU jobs (preprocessing) off the render and network threads, with
// limits a client cannot lift: a fixed number of worker threads, a bounded
// number of jobs waiting for one, one job per key, and interest counted per
// owner (a session). A second submit of a key that is queued or running
// joins that job; an owner that releases its interest (cancel, gone, wants
// something else) leaves the job to the others, and a job nobody wants any
// more is cancelled: taken off the queue at once, or told through its
// CancelToken to stop. Its key can then be submitted again. A job that
// finishes anyway (for example because it only had to read a cache file)
// is Done.
//
// No exception leaves a worker: a job that throws ends Failed with the
// exception's message. stop() (and the destructor) cancels every job and
// joins the workers; it returns as soon as the running jobs notice their
// token.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "obscura/util/CancelToken.h"
#include "obscura/util/Result.h"

namespace obscura {

struct BackgroundJobsOptions {
    int workers = 1;                 // jobs running at once (config max_background_jobs)
    std::size_t maxQueued = 4;       // jobs waiting for a worker (config max_queued_jobs)
    std::size_t keepFinished = 256;  // finished jobs whose status can still be asked for
    // Called (with the runner's lock held: keep it short) whenever the
    // number of queued or running jobs changes; for gauges.
    std::function<void(std::size_t queued, std::size_t running)> onCountsChanged;
    // Called with a job's id once a job that ran has finished (done, failed
    // or cancelled), on its worker, outside the runner's lock: waiters hear
    // of it at once rather than at their next poll. Keep it short.
    std::function<void(std::uint32_t id)> onFinished;
};

struct JobStatus {
    enum class State { Queued, Running, Done, Failed, Cancelled };
    State state = State::Queued;
    std::uint32_t id = 0;
    std::string key;
    double fraction = 0.0;
    std::string message;         // stage while running, the reason once failed
    std::size_t interested = 0;  // owners waiting for it

    bool finished() const {
        return state == State::Done || state == State::Failed || state == State::Cancelled;
    }
};

class BackgroundJobs;
struct BackgroundJob;  // BackgroundJobs.cpp

// What a running job gets: its cancel token to poll and a progress channel.
class JobControl {
  public:
    std::uint32_t id() const;
    const CancelToken& cancelToken() const;
    bool cancelled() const { return cancelToken().cancelled(); }
    // Fraction in [0, 1] and the stage's name, for status().
    void progress(double fraction, std::string_view stage);

  private:
    friend class BackgroundJobs;
    JobControl(BackgroundJobs& jobs, BackgroundJob& job) : mJobs(jobs), mJob(job) {}
    BackgroundJobs& mJobs;
    BackgroundJob& mJob;
};

class BackgroundJobs {
  public:
    using Owner = std::uint64_t;
    // The job's body, run on a worker. An error result ends it Failed, or
    // Cancelled when its token was set.
    using Work = std::function<Status(JobControl&)>;

    explicit BackgroundJobs(BackgroundJobsOptions options);
    ~BackgroundJobs();  // stop()
    BackgroundJobs(const BackgroundJobs&) = delete;
    BackgroundJobs& operator=(const BackgroundJobs&) = delete;

    // The id of the queued or running job for `key`, now with `owner`'s
    // interest (`work` is dropped when the key is already active), or of a
    // new job queued with `work`. Refused when workers + maxQueued jobs are
    // already active (the message says so), or once stopped.
    Result<std::uint32_t> submit(const std::string& key, Owner owner, Work work);
    // `owner` no longer waits for job `id`. A queued or running job left
    // with no interest is cancelled. False when `owner` was not waiting for
    // it (or it has finished).
    bool release(std::uint32_t id, Owner owner);
    // release() of every job `owner` waits for (a session that ends).
    void releaseAll(Owner owner);

    // Active jobs and the last `keepFinished` finished ones; nullopt for
    // older or unknown ids.
    std::optional<JobStatus> status(std::uint32_t id) const;
    // Until job `id` has finished (true) or `timeout` passed (false).
    bool waitFinished(std::uint32_t id, std::chrono::milliseconds timeout) const;

    struct Counts {
        std::size_t queued = 0;
        std::size_t running = 0;
    };
    Counts counts() const;
    const BackgroundJobsOptions& options() const { return mOptions; }

    // Cancels every job (queued ones never start), joins the workers.
    // Idempotent; submit() is refused afterwards.
    void stop();

  private:
    friend class JobControl;
    using Job = BackgroundJob;
    void workerLoop();
    void runJob(const std::shared_ptr<Job>& job);
    void finish(const std::shared_ptr<Job>& job, JobStatus::State state, std::string message);
    // mMutex held, all four.
    void dropQueued(const std::shared_ptr<Job>& job);
    void recordFinished(const std::shared_ptr<Job>& job);
    void forgetKey(const Job& job);
    void countsChanged();

    BackgroundJobsOptions mOptions;
    mutable std::mutex mMutex;
    std::condition_variable mWorkAvailable;
    mutable std::condition_variable mJobFinished;
    bool mStopping = false;
    std::deque<std::shared_ptr<Job>> mQueue;
    std::size_t mRunning = 0;
    std::map<std::string, std::shared_ptr<Job>> mActiveByKey;  // queued or running, wanted
    std::map<std::uint32_t, std::shared_ptr<Job>> mJobsById;   // active and recent
    std::deque<std::uint32_t> mFinishedOrder;                  // oldest first
    std::vector<std::thread> mWorkers;
};

}  // namespace obscura
