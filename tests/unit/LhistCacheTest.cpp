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
            EXPECT_EQ(store.task(id)->state, LhistTaskStatus::State::Done);
        }

    // A big job, cancelled: the task ends Cancelled quickly and the key
    // reports failed (no silent restart).
    LhistParameters slow = p;
    slow.clusters = 2048;
    slow.trainingSamples = 65536;
    slow.radius = 4;
    const auto big = makeVolume(40);
    auto pending = store.request(big, slow);
    ASSERT_TRUE(pending);
    ASSERT_FALSE(pending->ready);
    EXPECT_TRUE(store.cancel(pending->taskId));
    const auto cancelled = std::chrono::steady_clock::now();
    while (store.task(pending->taskId)->state == LhistTaskStatus::State::Running &&
           std::chrono::steady_clock::now() - cancelled < 30s)
        std::this_thread::sleep_for(10ms);
    EXPECT_EQ(store.task(pending->taskId)->state, LhistTaskStatus::State::Cancelled);
    EXPECT_LT(std::chrono::steady_clock::now() - cancelled, 10s);
    auto after = store.request(big, slow);
    ASSERT_TRUE(after);
    EXPECT_FALSE(after->ready);
    EXPECT_TRUE(after->failed);
    EXPECT_NE(after->message.find("cancelled"), std::string::npos);
    EXPECT_FALSE(store.cancel(pending->taskId));  // not running any more
}

}  // namespace
}  // namespace obscura
