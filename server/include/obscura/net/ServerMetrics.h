#pragma once
// Process-wide counters for /metrics and get_stats. Atomics: sessions, the
// render thread and the encode worker all update them.
#include <atomic>
#include <cstdint>
#include <string>

#include "obscura/util/StructureCacheStats.h"

namespace obscura {

// Sum and count of a duration, in microseconds: a Prometheus summary without
// quantiles.
struct DurationSummary {
    std::atomic<std::uint64_t> sumUs{0};
    std::atomic<std::uint64_t> count{0};
    void add(std::uint64_t us) {
        sumUs += us;
        ++count;
    }
};

struct ServerMetrics {
    std::atomic<std::uint64_t> sessions{0};
    std::atomic<std::uint64_t> sessionsTotal{0};
    std::atomic<std::uint64_t> framesRendered{0};
    std::atomic<std::uint64_t> framesSent{0};
    std::atomic<std::uint64_t> bytesSent{0};
    std::atomic<std::uint64_t> framesDropped{0};
    std::atomic<std::uint64_t> inputErrors{0};
    // Defences at work (docs/security.md).
    std::atomic<std::uint64_t> connectionsRefused{0};  // over a connection cap
    std::atomic<std::uint64_t> connectionsPending{0};  // upgraded, not yet admitted
    std::atomic<std::uint64_t> authTimeouts{0};        // closed before hello/auth finished
    std::atomic<std::uint64_t> originsRefused{0};      // upgrades from a foreign page
    std::atomic<std::uint64_t> framesDroppedQueue{0};  // dropped by the send-queue cap
    std::atomic<std::uint64_t> inputRateLimited{0};    // messages over the input rate
    std::atomic<std::uint64_t> gpuMemoryBytes{0};      // written by the render thread
    StructureCacheGauge structureCache;                // by kind; written by the render thread
    std::atomic<std::uint64_t> backgroundJobsQueued{0};
    std::atomic<std::uint64_t> backgroundJobsRunning{0};
    DurationSummary renderTime;
    DurationSummary encodeTime;

    // Prometheus text exposition format 0.0.4.
    std::string prometheusText() const;
};

}  // namespace obscura
