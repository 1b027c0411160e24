// The encoder pool's lanes (EncoderPool.h): urgent jobs never queue behind
// other sessions' long encodes, background workers run at a lower CPU
// priority, and each session's jobs still run one at a time, in order.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "obscura/encode/EncoderPool.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;

constexpr int LONG_PRIORITY = 2;  // a still (WorkKind order)

int niceOfThisThread() {
    errno = 0;
    return getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
}

// A job that blocks its worker until released.
struct Blocker {
    std::promise<void> started;
    std::promise<void> release;
    std::shared_future<void> released{release.get_future().share()};

    EncoderPool::Work work() {
        return [this](FrameEncoder&) {
            started.set_value();
            released.wait();
        };
    }
};

TEST(EncoderPoolTest, AnUrgentJobRunsWhileOtherSessionsLongEncodesHoldTheWorkers) {
    EncoderPool pool(2);
    EXPECT_EQ(pool.urgentWorkers(), 1);
    Blocker a, b;
    pool.submit(1, LONG_PRIORITY, a.work());
    pool.submit(2, LONG_PRIORITY, b.work());
    ASSERT_EQ(a.started.get_future().wait_for(10s), std::future_status::ready);
    // A pool without lanes starts b too (give it the time); this one keeps it queued.
    auto bStarted = b.started.get_future();
    EXPECT_EQ(bStarted.wait_for(200ms), std::future_status::timeout);
    std::promise<void> urgentRan;
    pool.submit(3, EncoderPool::URGENT, [&](FrameEncoder&) { urgentRan.set_value(); });
    // Both long jobs would hold both workers; one waits for the background lane.
    EXPECT_EQ(urgentRan.get_future().wait_for(10s), std::future_status::ready);
    EXPECT_EQ(pool.queued(), 1u);  // b, behind a in the background lane
    a.release.set_value();
    EXPECT_EQ(bStarted.wait_for(10s), std::future_status::ready);
    b.release.set_value();
    pool.stop();
}

TEST(EncoderPoolTest, BackgroundWorkersRunAtALowerCpuPriority) {
    const int base = niceOfThisThread();
    EncoderPool pool(2);
    std::promise<int> background, urgent;
    pool.submit(1, LONG_PRIORITY, [&](FrameEncoder&) { background.set_value(niceOfThisThread()); });
    pool.submit(2, EncoderPool::URGENT,
                [&](FrameEncoder&) { urgent.set_value(niceOfThisThread()); });
    EXPECT_EQ(urgent.get_future().get(), base);
    EXPECT_EQ(background.get_future().get(), std::min(19, base + EncoderPool::BACKGROUND_NICE));
    pool.stop();
}

TEST(EncoderPoolTest, ASessionsJobsRunInOrderAcrossLanes) {
    EncoderPool pool(2);
    std::mutex m;
    std::vector<int> order;
    auto record = [&](int n) {
        return [&, n](FrameEncoder&) {
            std::this_thread::sleep_for(n == 0 ? 50ms : 0ms);  // the still takes longer
            std::lock_guard lock(m);
            order.push_back(n);
        };
    };
    pool.submit(7, LONG_PRIORITY, record(0));
    pool.submit(7, EncoderPool::URGENT, record(1));
    pool.submit(7, LONG_PRIORITY, record(2));
    pool.stop();  // drains the queue
    EXPECT_EQ(order, (std::vector<int>{0, 1, 2}));
}

TEST(EncoderPoolTest, OneWorkerRunsEveryKind) {
    EncoderPool pool(1);
    std::promise<void> still, interactive;
    pool.submit(1, LONG_PRIORITY, [&](FrameEncoder&) { still.set_value(); });
    pool.submit(2, EncoderPool::URGENT, [&](FrameEncoder&) { interactive.set_value(); });
    EXPECT_EQ(still.get_future().wait_for(10s), std::future_status::ready);
    EXPECT_EQ(interactive.get_future().wait_for(10s), std::future_status::ready);
    pool.stop();
}

}  // namespace
}  // namespace obscura
