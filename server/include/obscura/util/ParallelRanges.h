#pragma once
// One-off CPU work split over a few threads: body(begin, end) on contiguous
// ranges of [0, count), the calling thread taking the last one. For work that
// runs once per dataset (a brick grid, a proxy's assembly), where a pool of
// its own would sit idle. `body` must not throw: a worker's exception would
// end the process; catch inside it.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <mutex>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "obscura/util/Result.h"

namespace obscura {

// The first failure of the ranges' bodies: the others see failed() and stop.
class FirstFailure {
  public:
    void set(Status failure) {
        std::lock_guard lock(mMutex);
        if (!mFailed.exchange(true)) mFirst = std::move(failure);
    }
    bool failed() const { return mFailed.load(); }
    // After parallelRanges has returned: the first failure, or success.
    Status take() { return std::move(mFirst); }

  private:
    std::mutex mMutex;
    std::atomic<bool> mFailed{false};
    Status mFirst;
};

template <typename Body>
void parallelRanges(std::size_t count, std::size_t maxThreads, const Body& body) {
    const std::size_t threads = std::clamp<std::size_t>(
        std::min<std::size_t>(std::thread::hardware_concurrency(), maxThreads), 1,
        std::max<std::size_t>(count, 1));
    std::vector<std::thread> workers;
    for (std::size_t t = 0; t + 1 < threads; ++t) {
        const std::size_t begin = count * t / threads;
        const std::size_t end = count * (t + 1) / threads;
        try {
            workers.emplace_back([&body, begin, end] { body(begin, end); });
        } catch (const std::system_error&) {
            body(begin, end);  // no thread to be had: this one does it
        }
    }
    body(count * (threads - 1) / threads, count);
    for (std::thread& w : workers) w.join();
}

}  // namespace obscura
