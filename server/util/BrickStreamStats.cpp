#include "obscura/util/BrickStreamStats.h"

#include <algorithm>
#include <sstream>

namespace obscura {
namespace {

double ratio(std::uint64_t part, std::uint64_t whole) {
    return whole == 0 ? 0.0 : static_cast<double>(part) / static_cast<double>(whole);
}

}  // namespace

BrickStreamStats& BrickStreamStats::process() {
    static BrickStreamStats stats;
    return stats;
}

void BrickStreamStats::noteResident(std::int64_t delta) {
    mResident += delta;
}

void BrickStreamStats::noteFrame(std::uint64_t uploaded, std::uint64_t used, std::uint64_t missed,
                                 Clock::time_point now) {
    std::lock_guard lock(mMutex);
    ++mFrames;
    mStreamed += uploaded;
    mHit += used;
    mMissed += missed;
    if (uploaded != 0) {
        mRecent.emplace_back(now, uploaded);
        mRecentSum += uploaded;
    }
    trim(now);
}

void BrickStreamStats::noteCpuLookup(bool hit) {
    ++(hit ? mCpuHits : mCpuMisses);
}

void BrickStreamStats::trim(Clock::time_point now) const {
    // Bounded: one entry per frame that uploaded, within WINDOW.
    while (!mRecent.empty() && now - mRecent.front().first > WINDOW) {
        mRecentSum -= mRecent.front().second;
        mRecent.pop_front();
    }
}

BrickStreamStats::Snapshot BrickStreamStats::snapshot(Clock::time_point now) const {
    Snapshot s;
    s.residentBytes = static_cast<std::uint64_t>(std::max<std::int64_t>(0, mResident.load()));
    s.cpuHits = mCpuHits.load();
    s.cpuMisses = mCpuMisses.load();
    std::lock_guard lock(mMutex);
    trim(now);
    s.drawn = mFrames != 0 || s.residentBytes != 0;
    s.streamedTotal = mStreamed;
    s.streamedPerSecond =
        static_cast<double>(mRecentSum) / std::chrono::duration<double>(WINDOW).count();
    s.lookupsHit = mHit;
    s.lookupsMissed = mMissed;
    return s;
}

double BrickStreamStats::Snapshot::hitRate() const {
    return ratio(lookupsHit, lookupsHit + lookupsMissed);
}

double BrickStreamStats::Snapshot::cpuHitRate() const {
    return ratio(cpuHits, cpuHits + cpuMisses);
}

std::string BrickStreamStats::prometheusText() const {
    const Snapshot s = snapshot();
    std::ostringstream out;
    auto metric = [&](const char* name, const char* help, const char* type, auto value) {
        out << "# HELP " << name << ' ' << help << "\n# TYPE " << name << ' ' << type << '\n'
            << name << ' ' << value << '\n';
    };
    metric("obscura_brick_resident_bytes", "Bytes of bricks resident in GPU brick pools.", "gauge",
           s.residentBytes);
    metric("obscura_bricks_streamed_total", "Bricks uploaded to GPU brick pools.", "counter",
           s.streamedTotal);
    metric("obscura_bricks_streamed_per_second", "Bricks uploaded per second over the last 5 s.",
           "gauge", s.streamedPerSecond);
    out << "# HELP obscura_brick_lookups_total Bricks the rays used (hit: resident) or missed.\n"
           "# TYPE obscura_brick_lookups_total counter\n"
        << "obscura_brick_lookups_total{result=\"hit\"} " << s.lookupsHit << '\n'
        << "obscura_brick_lookups_total{result=\"miss\"} " << s.lookupsMissed << '\n';
    out << "# HELP obscura_brick_cache_reads_total Brick reads from the CPU brick cache.\n"
           "# TYPE obscura_brick_cache_reads_total counter\n"
        << "obscura_brick_cache_reads_total{result=\"hit\"} " << s.cpuHits << '\n'
        << "obscura_brick_cache_reads_total{result=\"miss\"} " << s.cpuMisses << '\n';
    return out.str();
}

}  // namespace obscura
