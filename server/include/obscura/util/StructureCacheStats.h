#pragma once
// What the structure cache holds, as /metrics reports it: resident bytes per
// kind of structure (StructureKey's kind: "scalar", "gradient", each method's
// structures), the budget, and hit, miss and eviction counts. The render
// thread publishes a snapshot; the HTTP threads read it.
#include <cstdint>
#include <map>
#include <mutex>
#include <string>

namespace obscura {

struct StructureCacheStats {
    std::uint64_t budgetBytes = 0;
    std::uint64_t residentBytes = 0;
    std::map<std::string, std::uint64_t> residentBytesByKind;
    std::uint64_t hits = 0;
    std::uint64_t misses = 0;
    std::uint64_t evictions = 0;
};

// The latest snapshot, shared between threads.
class StructureCacheGauge {
  public:
    void publish(StructureCacheStats stats) {
        std::lock_guard lock(mMutex);
        mStats = std::move(stats);
    }
    StructureCacheStats snapshot() const {
        std::lock_guard lock(mMutex);
        return mStats;
    }
    // The snapshot in Prometheus text format 0.0.4.
    std::string prometheusText() const;

  private:
    mutable std::mutex mMutex;
    StructureCacheStats mStats;
};

}  // namespace obscura
