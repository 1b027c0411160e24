#pragma once
// Loads the bricks rays asked for in the background: a few threads
// decompress them through the volume's CPU BrickCache while the GL thread
// renders; the GL thread collects finished bricks and uploads them within
// its per-frame budget. Bounded: at most `maxPending` bricks are queued,
// loading or waiting to be collected (further requests are dropped and
// asked again by a later frame). No exception leaves a thread: a brick that
// fails to load is counted and dropped.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <span>
#include <thread>
#include <unordered_set>
#include <vector>

#include "obscura/bricks/BrickCache.h"

namespace obscura {

class BrickedVolume;

struct LoadedBrick {
    std::uint64_t index = 0;
    BrickData data;
};

class BrickLoader {
  public:
    BrickLoader(std::shared_ptr<BrickedVolume> volume, int threads, std::size_t maxPending);
    ~BrickLoader();
    BrickLoader(const BrickLoader&) = delete;
    BrickLoader& operator=(const BrickLoader&) = delete;

    // Queues the bricks not already pending; returns how many it took.
    std::size_t request(std::span<const std::uint64_t> bricks);
    // Up to `max` loaded bricks, in the order they finished.
    std::vector<LoadedBrick> takeReady(std::size_t max);
    std::size_t pending() const;
    std::uint64_t failures() const;
    std::uint64_t loaded() const;

  private:
    void run() noexcept;

    std::shared_ptr<BrickedVolume> mVolume;
    std::size_t mMaxPending;
    mutable std::mutex mMutex;
    std::condition_variable mWake;
    std::deque<std::uint64_t> mQueue;
    std::deque<LoadedBrick> mReady;
    std::unordered_set<std::uint64_t> mPending;  // queued, loading or ready
    std::uint64_t mFailures = 0;
    std::uint64_t mLoaded = 0;
    bool mStop = false;
    std::vector<std::thread> mThreads;
};

}  // namespace obscura
