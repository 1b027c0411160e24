#pragma once
// What the bricked renderer streams, for the whole process
// (docs/large-volumes.md "Statistics"): bytes of bricks resident in GPU
// brick pools, bricks uploaded (in total and per second over the last
// WINDOW), the rays' brick lookups that found their brick resident, and the
// CPU brick cache's hits and misses. The pools (GL thread) and the brick
// caches (loader threads) write it; get_stats and /metrics read it.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <utility>

namespace obscura {

class BrickStreamStats {
  public:
    using Clock = std::chrono::steady_clock;
    static constexpr auto WINDOW = std::chrono::seconds(5);

    // The process's one instance.
    static BrickStreamStats& process();

    // A pool's resident bytes changed by `delta` (negative when it shrank or went).
    void noteResident(std::int64_t delta);
    // One frame of a pool: bricks it uploaded, bricks its rays used that
    // were resident, bricks they wanted and missed.
    void noteFrame(std::uint64_t uploaded, std::uint64_t used, std::uint64_t missed,
                   Clock::time_point now = Clock::now());
    void noteCpuLookup(bool hit);

    struct Snapshot {
        bool drawn = false;  // a bricked frame was drawn or a brick is resident
        std::uint64_t residentBytes = 0;
        std::uint64_t streamedTotal = 0;
        double streamedPerSecond = 0.0;
        std::uint64_t lookupsHit = 0;
        std::uint64_t lookupsMissed = 0;
        std::uint64_t cpuHits = 0;
        std::uint64_t cpuMisses = 0;
        double hitRate() const;
        double cpuHitRate() const;
    };
    Snapshot snapshot(Clock::time_point now = Clock::now()) const;
    // Prometheus text format 0.0.4.
    std::string prometheusText() const;

  private:
    // mMutex held: forgets uploads older than WINDOW.
    void trim(Clock::time_point now) const;

    std::atomic<std::int64_t> mResident{0};
    std::atomic<std::uint64_t> mCpuHits{0};
    std::atomic<std::uint64_t> mCpuMisses{0};
    mutable std::mutex mMutex;
    std::uint64_t mFrames = 0;
    std::uint64_t mStreamed = 0;
    std::uint64_t mHit = 0;
    std::uint64_t mMissed = 0;
    mutable std::deque<std::pair<Clock::time_point, std::uint64_t>> mRecent;  // uploads
    mutable std::uint64_t mRecentSum = 0;
};

}  // namespace obscura
