// The lhist disk cache and the store in front of it: round trip, damaged
// files recomputed (never trusted, never a crash), keys per parameter, one
// background job per key however many ask, cancellation.
#include "render/lhist/LhistCache.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "VolumeTestUtil.h"
#include "obscura/render/Scene.h"
#include "render/lhist/LhistStore.h"

namespace obscura {
namespace {

using namespace std::chrono_literals;

std::shared_ptr<const Volume> makeVolume(int size) {
    auto v = std::make_shared<Volume>(glm::ivec3(size), ScalarType::UInt8);
    for (int z = 0; z < size; ++z)
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x)
                v->setValue(x, y, z, (x + 2 * y) % 9 < 4 ? 200.0 : 10.0 * z);
    v->invalidateCache();
    return v;
}

LhistParameters smallParameters() {
    LhistParameters p;
    p.radius = 2;
    p.clusters = 8;
    p.trainingSamples = 800;
    p.lbgIterations = 4;
    return p;
}

ClusteredHistograms sample() {
    ClusteredHistograms h;
    h.dims = {3, 2, 2};
    h.bins = 4;
    h.clusters = 2;
    h.radius = 2;
    h.codebook = {0.1f, 0.2f, 0.3f, 0.4f, 1.0f, 0.0f, 0.5f, 0.25f};
    h.forwardIds = {0, 1, 1, 0, 1, 0, 0, 0, 1, 1, 1, 0};
    h.backwardIds = {1, 1, 1, 0, 0, 0, 1, 0, 1, 0, 1, 0};
    return h;
}

TEST(LhistCache, RoundTripAndEveryDamageIsRefused) {
    test::TempDir dir;
    LhistCache cache(dir.path() / "nested" / "lhist");
    LhistParameters p = smallParameters();
    p.bins = 4;
    p.clusters = 2;
    const ClusteredHistograms h = sample();
    ASSERT_TRUE(cache.store(42, p, h));
    auto loaded = cache.load(42, p, h.dims);
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_EQ((*loaded)->codebook, h.codebook);
    EXPECT_EQ((*loaded)->forwardIds, h.forwardIds);
    EXPECT_EQ((*loaded)->backwardIds, h.backwardIds);
    EXPECT_EQ((*loaded)->clusters, 2);
    // No temporary files left behind.
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(cache.directory())) {
        ++files;
        EXPECT_EQ(e.path().extension(), ".lhist");
    }
    EXPECT_EQ(files, 1);

    // Other fingerprint, parameters or dims: not this file.
    EXPECT_NE(cache.load(43, p, h.dims).message().find("not cached"), std::string::npos);
    LhistParameters other = p;
    other.seed = 7;
    EXPECT_FALSE(cache.load(42, other, h.dims));
    EXPECT_FALSE(cache.load(42, p, glm::ivec3(2, 3, 2)));

    const auto path = cache.pathFor(42, p);
    const std::vector<std::uint8_t> good = test::readBytes(path);
    // Truncated anywhere: refused.
    for (std::size_t keep : {std::size_t{0}, std::size_t{10}, good.size() / 2, good.size() - 1}) {
        test::writeBytes(path, good.data(), keep);
        auto r = cache.load(42, p, h.dims);
        EXPECT_FALSE(r) << "kept " << keep << " bytes";
    }
    // One flipped payload byte: CRC mismatch.
    std::vector<std::uint8_t> bad = good;
    bad[bad.size() - 3] ^= 0x40;
    test::writeBytes(path, bad);
    auto corrupt = cache.load(42, p, h.dims);
    ASSERT_FALSE(corrupt);
    EXPECT_NE(corrupt.message().find("CRC"), std::string::npos) << corrupt.message();
    // Wrong magic / version.
    bad = good;
    bad[0] = 'X';
    test::writeBytes(path, bad);
    EXPECT_FALSE(cache.load(42, p, h.dims));
    bad = good;
    bad[8] = 99;
    test::writeBytes(path, bad);
    EXPECT_NE(cache.load(42, p, h.dims).message().find("version"), std::string::npos);
    EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the standard check value
}

TEST(LhistStore, ComputesOnceThenServesMemoryAndDiskAndRecomputesDamagedFiles) {
    test::TempDir dir;
    const auto volume = makeVolume(12);
    const LhistParameters p = smallParameters();
    LhistStoreOptions options;
    options.cacheDirectory = dir.path();
    {
        LhistStore store(options);
        auto a = store.request(volume, p);
        ASSERT_TRUE(a);
        ASSERT_TRUE(a->ready) << a->message;
        auto b = store.request(volume, p);
        ASSERT_TRUE(b && b->ready);
        EXPECT_EQ(a->ready, b->ready);  // shared, from memory
        EXPECT_EQ(store.counters().computed, 1);
        EXPECT_EQ(store.counters().started, 1);
    }
    const LhistCache cache(dir.path());
    const auto path = cache.pathFor(volumeFingerprint(*volume), p);
    ASSERT_TRUE(std::filesystem::exists(path));
    {
        LhistStore store(options);  // "after a restart"
        auto a = store.request(volume, p);
        ASSERT_TRUE(a && a->ready);
        EXPECT_EQ(store.counters().computed, 0);
        EXPECT_EQ(store.counters().loadedFromDisk, 1);
    }
    // A truncated file: warning, recompute, rewritten whole.
    const auto good = test::readBytes(path);
    test::writeBytes(path, good.data(), good.size() / 3);
    {
        LhistStore store(options);
        auto a = store.request(volume, p);
        ASSERT_TRUE(a && a->ready);
        EXPECT_EQ(store.counters().rejectedFiles, 1);
        EXPECT_EQ(store.counters().computed, 1);
    }
    EXPECT_EQ(test::readBytes(path).size(), good.size());
    // Other parameters: another key, another file.
    LhistParameters other = p;
    other.radius = 3;
    {
        LhistStore store(options);
        auto a = store.request(volume, other);
        ASSERT_TRUE(a && a->ready);
        EXPECT_EQ(store.counters().computed, 1);
    }
    EXPECT_TRUE(std::filesystem::exists(cache.pathFor(volumeFingerprint(*volume), other)));
    LhistParameters invalid = p;
    invalid.clusters = 0;
    LhistStore store(options);
    EXPECT_FALSE(store.request(volume, invalid));
}

TEST(LhistStore, BackgroundRunsOneJobPerKeyForManyCallersAndCancels) {
    LhistStoreOptions options;
    options.background = true;
    options.threads = 1;
    LhistStore store(options);
    const auto volume = makeVolume(14);
    const LhistParameters p = smallParameters();
    std::vector<std::thread> callers;
    std::vector<std::uint32_t> ids(6, 0);
    for (int i = 0; i < 6; ++i)
        callers.emplace_back([&, i] {
            auto a = store.request(volume, p);
            if (a && !a->ready) ids[static_cast<std::size_t>(i)] = a->taskId;
        });
    for (auto& t : callers) t.join();
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    std::shared_ptr<const ClusteredHistograms> ready;
    while (!ready && std::chrono::steady_clock::now() < deadline) {
        auto a = store.request(volume, p);
        ASSERT_TRUE(a);
        ready = a->ready;
        std::this_thread::sleep_for(5ms);
    }
    ASSERT_TRUE(ready);
    EXPECT_EQ(store.counters().started, 1);
    EXPECT_EQ(store.counters().computed, 1);
    for (std::uint32_t id : ids)
        if (id != 0) {
            EXPECT_EQ(id, ids[0] != 0 ? ids[0] : id);
            EXPECT_EQ(store.taskStatus(id)->state, BackgroundTaskState::Done);
        }

    // A big job, cancelled by its only requester: the task ends Cancelled
    // quickly, and that requester's key reports failed (no silent restart).
    LhistParameters slow = p;
    slow.clusters = 2048;
    slow.trainingSamples = 65536;
    slow.radius = 4;
    const auto big = makeVolume(40);
    auto pending = store.request(big, slow);
    ASSERT_TRUE(pending);
    ASSERT_FALSE(pending->ready);
    EXPECT_TRUE(store.cancel(pending->taskId, 0));
    const auto cancelled = std::chrono::steady_clock::now();
    while (store.taskStatus(pending->taskId)->state == BackgroundTaskState::Running &&
           std::chrono::steady_clock::now() - cancelled < 30s)
        std::this_thread::sleep_for(10ms);
    EXPECT_EQ(store.taskStatus(pending->taskId)->state, BackgroundTaskState::Cancelled);
    EXPECT_LT(std::chrono::steady_clock::now() - cancelled, 10s);
    auto after = store.request(big, slow);
    ASSERT_TRUE(after);
    EXPECT_FALSE(after->ready);
    EXPECT_TRUE(after->failed);
    EXPECT_NE(after->message.find("cancelled"), std::string::npos);
    EXPECT_FALSE(store.cancel(pending->taskId, 0));  // not running any more
}

// Slow enough to be cancelled long before it ends (tens of seconds).
LhistParameters slowParameters() {
    LhistParameters slow = smallParameters();
    slow.clusters = 2048;
    slow.trainingSamples = 65536;
    slow.radius = 4;
    return slow;
}

BackgroundTaskState endState(const LhistStore& store, std::uint32_t taskId) {
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (store.taskStatus(taskId)->state == BackgroundTaskState::Running &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(10ms);
    return store.taskStatus(taskId)->state;
}

TEST(LhistStore, ACancelHoldsOnlyForItsRequesterAndTheKeyStartsAgain) {
    LhistStoreOptions options;
    options.background = true;
    options.threads = 1;
    LhistStore store(options);
    const auto big = makeVolume(40);
    const LhistParameters slow = slowParameters();
    auto first = store.request(big, slow, 1);
    ASSERT_TRUE(first);
    ASSERT_FALSE(first->ready || first->failed);
    auto shared = store.request(big, slow, 2);
    ASSERT_TRUE(shared);
    EXPECT_EQ(shared->taskId, first->taskId);      // one job, two waiting
    EXPECT_FALSE(store.cancel(first->taskId, 3));  // 3 waits for nothing
    EXPECT_TRUE(store.cancel(first->taskId, 1));
    // Requester 2 still waits: the job runs on, and 1 is told "cancelled".
    EXPECT_EQ(store.taskStatus(first->taskId)->state, BackgroundTaskState::Running);
    auto declined = store.request(big, slow, 1);
    ASSERT_TRUE(declined);
    EXPECT_TRUE(declined->failed);
    EXPECT_NE(declined->message.find("cancelled"), std::string::npos);
    EXPECT_EQ(store.taskStatus(first->taskId)->state, BackgroundTaskState::Running);
    // The last one goes: the job stops, and the key can be started again,
    // by anyone (by 1 once it asked for something else in between).
    store.release(2);
    EXPECT_EQ(endState(store, first->taskId), BackgroundTaskState::Cancelled);
    auto again = store.request(big, slow, 2);
    ASSERT_TRUE(again);
    EXPECT_FALSE(again->failed) << again->message;
    EXPECT_NE(again->taskId, first->taskId);
    EXPECT_EQ(store.taskStatus(again->taskId)->state, BackgroundTaskState::Running);
    store.release(1);
    auto byOne = store.request(big, slow, 1);
    ASSERT_TRUE(byOne);
    EXPECT_FALSE(byOne->failed);
    EXPECT_EQ(byOne->taskId, again->taskId);
    EXPECT_EQ(store.jobCounts().running + store.jobCounts().queued, 1u);  // one job for both
}

TEST(LhistStore, ARequesterWaitsForOneJobAndAFullQueueRefuses) {
    LhistStoreOptions options;
    options.background = true;
    options.threads = 1;
    options.jobs.workers = 1;
    options.jobs.maxQueued = 1;
    LhistStore store(options);
    const auto big = makeVolume(40);
    LhistParameters a = slowParameters();
    LhistParameters b = a;
    b.radius = 3;
    LhistParameters c = a;
    c.radius = 2;
    auto first = store.request(big, a, 1);
    ASSERT_TRUE(first && !first->failed);
    // Requester 1 moves on to b: nobody waits for a any more.
    auto second = store.request(big, b, 1);
    ASSERT_TRUE(second && !second->failed);
    EXPECT_EQ(endState(store, first->taskId), BackgroundTaskState::Cancelled);
    // b runs (or waits for the worker a leaves); c fills the queue; a
    // fourth key finds no room and is refused, with nothing started.
    auto third = store.request(big, c, 2);
    ASSERT_TRUE(third && !third->failed) << third->message;
    auto refused = store.request(big, a, 3);
    ASSERT_TRUE(refused);
    EXPECT_TRUE(refused->failed);
    EXPECT_TRUE(refused->refused);
    EXPECT_NE(refused->message.find("limit"), std::string::npos) << refused->message;
    // Joining an active job is no new job: allowed.
    auto joined = store.request(big, c, 3);
    ASSERT_TRUE(joined && !joined->failed);
    EXPECT_EQ(joined->taskId, third->taskId);
    // Its requesters gone, every job stops.
    store.release(1);
    store.release(2);
    store.release(3);
    EXPECT_EQ(endState(store, second->taskId), BackgroundTaskState::Cancelled);
    EXPECT_EQ(endState(store, third->taskId), BackgroundTaskState::Cancelled);
    EXPECT_EQ(store.jobCounts().running + store.jobCounts().queued, 0u);
}

TEST(LhistCache, CapRemovesTheLeastRecentlyUsedFiles) {
    test::TempDir dir;
    LhistParameters p = smallParameters();
    p.bins = 4;
    p.clusters = 2;
    const ClusteredHistograms h = sample();
    const LhistCache probe(dir.path());
    ASSERT_TRUE(probe.store(1, p, h));
    const std::uint64_t fileBytes = probe.totalBytes();
    ASSERT_GT(fileBytes, 0u);
    std::filesystem::remove(probe.pathFor(1, p));

    // Room for two files.
    const LhistCache cache(dir.path(), fileBytes * 2 + fileBytes / 2);
    const auto old = std::filesystem::file_time_type::clock::now() - 1h;
    ASSERT_TRUE(cache.store(1, p, h));
    std::filesystem::last_write_time(cache.pathFor(1, p), old);
    ASSERT_TRUE(cache.store(2, p, h));
    std::filesystem::last_write_time(cache.pathFor(2, p), old + 1min);
    // Reading 1 makes it the most recently used: 2 goes first.
    ASSERT_TRUE(cache.load(1, p, h.dims));
    ASSERT_TRUE(cache.store(3, p, h));
    EXPECT_TRUE(std::filesystem::exists(cache.pathFor(1, p)));
    EXPECT_FALSE(std::filesystem::exists(cache.pathFor(2, p)));
    EXPECT_TRUE(std::filesystem::exists(cache.pathFor(3, p)));
    EXPECT_LE(cache.totalBytes(), fileBytes * 2 + fileBytes / 2);
    // Rewriting an entry does not count it twice.
    ASSERT_TRUE(cache.store(3, p, h));
    EXPECT_TRUE(std::filesystem::exists(cache.pathFor(1, p)));

    // A leftover temporary file of a writer that died goes once it is old.
    const auto stale = dir.path() / "0000000000000009-x.lhist.tmp.1.0";
    test::writeBytes(stale, std::vector<std::uint8_t>(10, 0));
    std::filesystem::last_write_time(stale, old);
    ASSERT_TRUE(cache.store(4, p, h));
    EXPECT_FALSE(std::filesystem::exists(stale));

    // A file larger than the cap is not written at all.
    const LhistCache tiny(dir.path() / "tiny", fileBytes - 1);
    const Status refused = tiny.store(5, p, h);
    EXPECT_FALSE(refused);
    EXPECT_NE(refused.message().find("cap"), std::string::npos);
    EXPECT_FALSE(std::filesystem::exists(tiny.pathFor(5, p)));
}

}  // namespace
}  // namespace obscura
