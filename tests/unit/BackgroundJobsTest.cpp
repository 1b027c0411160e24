// The background job runner: a fixed number of workers, a bounded queue,
// one job per key, interest per owner (a job nobody waits for stops and its
// key starts again), exceptions as failures, stop() cancels and joins.
// Jobs block on latches and their cancel token, so no test depends on
// timing.
#include "obscura/util/BackgroundJobs.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <latch>
#include <mutex>
#include <semaphore>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace obscura {
namespace {

using namespace std::chrono_literals;
using State = JobStatus::State;

constexpr auto WAIT = 30s;  // only ever reached when a test fails

// Until its token is set; the cooperative cancel every real job does.
Status untilCancelled(JobControl& control) {
    while (!control.cancelled()) std::this_thread::sleep_for(1ms);
    return makeError("stopped: cancelled");
}

State finalState(const BackgroundJobs& jobs, std::uint32_t id) {
    EXPECT_TRUE(jobs.waitFinished(id, WAIT));
    return jobs.status(id).value().state;
}

TEST(BackgroundJobs, RunsAtMostItsWorkersAtOnceAndTheRestInOrder) {
    BackgroundJobsOptions options;
    options.workers = 2;
    options.maxQueued = 8;
    BackgroundJobs jobs(options);
    std::counting_semaphore<8> started(0);
    std::latch gate(1);
    std::atomic<int> running{0};
    std::atomic<int> mostAtOnce{0};
    std::vector<std::uint32_t> ids;
    for (int i = 0; i < 5; ++i) {
        auto id = jobs.submit("job" + std::to_string(i), 1, [&](JobControl&) -> Status {
            const int now = ++running;
            int seen = mostAtOnce.load();
            while (now > seen && !mostAtOnce.compare_exchange_weak(seen, now)) {
            }
            started.release();
            gate.wait();
            --running;
            return {};
        });
        ASSERT_TRUE(id) << id.message();
        ids.push_back(*id);
    }
    started.acquire();
    started.acquire();
    EXPECT_EQ(jobs.counts().running, 2u);
    EXPECT_EQ(jobs.counts().queued, 3u);
    EXPECT_EQ(jobs.status(ids[4])->state, State::Queued);
    gate.count_down();
    for (std::uint32_t id : ids) EXPECT_EQ(finalState(jobs, id), State::Done);
    EXPECT_EQ(mostAtOnce.load(), 2);
    EXPECT_EQ(jobs.status(ids[0])->fraction, 1.0);
    EXPECT_EQ(jobs.counts().running + jobs.counts().queued, 0u);
}

TEST(BackgroundJobs, RefusesNewKeysBeyondTheQueueButJoinsActiveOnes) {
    BackgroundJobsOptions options;
    options.workers = 1;
    options.maxQueued = 2;
    std::size_t lastQueued = 99;
    options.onCountsChanged = [&](std::size_t queued, std::size_t) { lastQueued = queued; };
    BackgroundJobs jobs(options);
    std::latch gate(1);
    auto blocked = [&](JobControl&) -> Status {
        gate.wait();
        return {};
    };
    auto a = jobs.submit("a", 1, blocked);
    auto b = jobs.submit("b", 1, blocked);
    auto c = jobs.submit("c", 1, blocked);
    ASSERT_TRUE(a && b && c);
    auto refused = jobs.submit("d", 2, blocked);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.message().find("limit"), std::string::npos) << refused.message();
    // The same key again is no new job: it joins, whatever the queue holds.
    auto joined = jobs.submit("c", 2, blocked);
    ASSERT_TRUE(joined);
    EXPECT_EQ(*joined, *c);
    EXPECT_EQ(jobs.status(*c)->interested, 2u);
    gate.count_down();
    EXPECT_EQ(finalState(jobs, *c), State::Done);
    EXPECT_EQ(lastQueued, 0u);
    auto later = jobs.submit("d", 2, [](JobControl&) -> Status { return {}; });
    ASSERT_TRUE(later) << later.message();
    EXPECT_EQ(finalState(jobs, *later), State::Done);
}

TEST(BackgroundJobs, AJobRunsUntilItsLastOwnerLetsGo) {
    BackgroundJobs jobs({});
    std::binary_semaphore started(0);
    auto id = jobs.submit("k", 1, [&](JobControl& control) {
        started.release();
        return untilCancelled(control);
    });
    ASSERT_TRUE(id);
    started.acquire();
    EXPECT_EQ(jobs.submit("k", 2, nullptr).value(), *id);  // joined: its work is not needed
    EXPECT_FALSE(jobs.release(*id, 3));                    // never waited for it
    EXPECT_TRUE(jobs.release(*id, 1));
    EXPECT_FALSE(jobs.release(*id, 1));  // not twice
    EXPECT_EQ(jobs.status(*id)->state, State::Running);
    EXPECT_EQ(jobs.status(*id)->interested, 1u);
    EXPECT_TRUE(jobs.release(*id, 2));  // the last one: cancelled
    EXPECT_EQ(finalState(jobs, *id), State::Cancelled);
    EXPECT_NE(jobs.status(*id)->message.find("cancelled"), std::string::npos);
}

TEST(BackgroundJobs, ACancelledKeyStartsAgainAtOnce) {
    BackgroundJobs jobs({});
    std::binary_semaphore started(0);
    std::latch stopping(1);
    auto first = jobs.submit("k", 1, [&](JobControl& control) {
        started.release();
        while (!control.cancelled()) std::this_thread::sleep_for(1ms);
        stopping.wait();  // still winding down when the key is asked for again
        return Status(makeError("cancelled"));
    });
    ASSERT_TRUE(first);
    started.acquire();
    EXPECT_TRUE(jobs.release(*first, 1));
    // A new job, not the one that is stopping; it waits for the worker.
    std::atomic<bool> ranAgain{false};
    auto second = jobs.submit("k", 2, [&](JobControl&) -> Status {
        ranAgain = true;
        return {};
    });
    ASSERT_TRUE(second);
    EXPECT_NE(*second, *first);
    stopping.count_down();
    EXPECT_EQ(finalState(jobs, *first), State::Cancelled);
    EXPECT_EQ(finalState(jobs, *second), State::Done);
    EXPECT_TRUE(ranAgain);
}

TEST(BackgroundJobs, AQueuedJobNobodyWantsNeverRuns) {
    BackgroundJobs jobs({});
    std::binary_semaphore started(0);
    std::latch gate(1);
    auto running = jobs.submit("a", 1, [&](JobControl&) -> Status {
        started.release();
        gate.wait();
        return {};
    });
    started.acquire();  // the one worker is busy: the next job waits
    std::atomic<bool> ran{false};
    auto queued = jobs.submit("b", 2, [&](JobControl&) -> Status {
        ran = true;
        return {};
    });
    ASSERT_TRUE(running && queued);
    jobs.releaseAll(2);  // its session ended
    EXPECT_EQ(jobs.status(*queued)->state, State::Cancelled);
    EXPECT_EQ(jobs.counts().queued, 0u);
    gate.count_down();
    EXPECT_EQ(finalState(jobs, *running), State::Done);
    jobs.stop();
    EXPECT_FALSE(ran);
}

TEST(BackgroundJobs, AJobThatFinishesDespiteACancelIsDone) {
    // As a job that only reads a cache file: it completes before it looks.
    BackgroundJobs jobs({});
    std::binary_semaphore started(0);
    std::latch gate(1);
    auto id = jobs.submit("k", 1, [&](JobControl& control) -> Status {
        started.release();
        gate.wait();
        control.progress(0.5, "nearly");
        return {};
    });
    ASSERT_TRUE(id);
    started.acquire();
    EXPECT_TRUE(jobs.release(*id, 1));
    gate.count_down();
    EXPECT_EQ(finalState(jobs, *id), State::Done);
}

TEST(BackgroundJobs, ExceptionsBecomeFailuresAndTheWorkerGoesOn) {
    BackgroundJobs jobs({});
    auto thrown =
        jobs.submit("a", 1, [](JobControl&) -> Status { throw std::runtime_error("bad header"); });
    auto oom = jobs.submit("b", 1, [](JobControl&) -> Status { throw std::bad_alloc(); });
    auto odd = jobs.submit("c", 1, [](JobControl&) -> Status { throw 42; });
    auto failed = jobs.submit("d", 1, [](JobControl& control) -> Status {
        control.progress(0.25, "reading");
        return makeError("no such thing");
    });
    ASSERT_TRUE(thrown && oom && odd && failed);
    EXPECT_EQ(finalState(jobs, *thrown), State::Failed);
    EXPECT_NE(jobs.status(*thrown)->message.find("bad header"), std::string::npos);
    EXPECT_EQ(finalState(jobs, *oom), State::Failed);
    EXPECT_NE(jobs.status(*oom)->message.find("out of memory"), std::string::npos);
    EXPECT_EQ(finalState(jobs, *odd), State::Failed);
    EXPECT_EQ(finalState(jobs, *failed), State::Failed);
    EXPECT_EQ(jobs.status(*failed)->message, "no such thing");
    EXPECT_EQ(jobs.status(*failed)->fraction, 0.25);
    auto fine = jobs.submit("a", 1, [](JobControl&) -> Status { return {}; });
    ASSERT_TRUE(fine);
    EXPECT_EQ(finalState(jobs, *fine), State::Done);
}

// onFinished hears each job that ran, once, with its id, when its status is
// already final (a session asks for it then); a listener that throws does
// not take the worker down.
TEST(BackgroundJobs, OnFinishedHearsEachJobOnceItsStatusIsFinal) {
    BackgroundJobs* runner = nullptr;
    std::mutex heardMutex;
    std::vector<std::pair<std::uint32_t, State>> heard;
    std::counting_semaphore<8> finished(0);
    BackgroundJobsOptions options;
    options.onFinished = [&](std::uint32_t id) {
        {
            std::lock_guard lock(heardMutex);
            heard.emplace_back(id, runner->status(id).value().state);
        }
        finished.release();
        if (heard.size() == 1) throw std::runtime_error("a listener's own failure");
    };
    BackgroundJobs jobs(options);
    runner = &jobs;
    auto done = jobs.submit("a", 1, [](JobControl&) -> Status { return {}; });
    ASSERT_TRUE(done);
    ASSERT_TRUE(finished.try_acquire_for(WAIT));
    auto failed = jobs.submit("b", 1, [](JobControl&) -> Status { return makeError("no"); });
    ASSERT_TRUE(failed);
    ASSERT_TRUE(finished.try_acquire_for(WAIT));
    std::lock_guard lock(heardMutex);
    ASSERT_EQ(heard.size(), 2u);
    EXPECT_EQ(heard[0], std::make_pair(*done, State::Done));
    EXPECT_EQ(heard[1], std::make_pair(*failed, State::Failed));
}

TEST(BackgroundJobs, DestructionCancelsRunningJobsAndJoinsTheWorkers) {
    std::atomic<bool> exited{false};
    std::atomic<bool> queuedRan{false};
    std::uint32_t id = 0;
    {
        BackgroundJobsOptions options;
        options.workers = 1;
        BackgroundJobs jobs(options);
        std::binary_semaphore started(0);
        auto running = jobs.submit("a", 1, [&](JobControl& control) {
            started.release();
            Status s = untilCancelled(control);
            exited = true;
            return s;
        });
        auto queued = jobs.submit("b", 1, [&](JobControl&) -> Status {
            queuedRan = true;
            return {};
        });
        ASSERT_TRUE(running && queued);
        id = *running;
        started.acquire();
        jobs.stop();
        EXPECT_TRUE(exited);  // joined: the job had returned
        EXPECT_EQ(jobs.status(id)->state, State::Cancelled);
        EXPECT_EQ(jobs.status(*queued)->state, State::Cancelled);
        EXPECT_FALSE(jobs.submit("c", 1, [](JobControl&) -> Status { return {}; }));
        jobs.stop();  // twice is fine
    }
    EXPECT_FALSE(queuedRan);
    // And with nothing stopped by hand: the destructor does the same.
    std::atomic<bool> exitedToo{false};
    {
        BackgroundJobs jobs({});
        std::binary_semaphore started(0);
        ASSERT_TRUE(jobs.submit("a", 1, [&](JobControl& control) {
            started.release();
            Status s = untilCancelled(control);
            exitedToo = true;
            return s;
        }));
        started.acquire();
    }
    EXPECT_TRUE(exitedToo);
}

TEST(BackgroundJobs, FinishedJobsAreForgottenBeyondTheirBound) {
    BackgroundJobsOptions options;
    options.keepFinished = 2;
    BackgroundJobs jobs(options);
    std::vector<std::uint32_t> ids;
    for (int i = 0; i < 4; ++i) {
        auto id = jobs.submit("k" + std::to_string(i), 1, [](JobControl&) -> Status { return {}; });
        ASSERT_TRUE(id);
        EXPECT_EQ(finalState(jobs, *id), State::Done);
        ids.push_back(*id);
    }
    EXPECT_FALSE(jobs.status(ids[0]).has_value());
    EXPECT_FALSE(jobs.status(ids[1]).has_value());
    EXPECT_TRUE(jobs.status(ids[3]).has_value());
}

}  // namespace
}  // namespace obscura
