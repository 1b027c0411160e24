#include "obscura/render/StructureCache.h"

#include <gtest/gtest.h>

namespace obscura {
namespace {

struct FakeStructure : GpuStructure {
    explicit FakeStructure(std::size_t b) : bytes(b) {}
    std::size_t memoryBytes() const override { return bytes; }
    std::size_t bytes;
};

Result<std::shared_ptr<FakeStructure>> make(std::size_t bytes) {
    return std::make_shared<FakeStructure>(bytes);
}

TEST(StructureCache, BuildsOnceAndShares) {
    StructureCache cache(1000);
    int builds = 0;
    auto build = [&]() -> Result<std::shared_ptr<FakeStructure>> {
        ++builds;
        return make(10);
    };
    auto a = cache.getOrBuild<FakeStructure>("a", build);
    auto b = cache.getOrBuild<FakeStructure>("a", build);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->get(), b->get());
    EXPECT_EQ(builds, 1);
}

TEST(StructureCache, EvictsLeastRecentlyUsedUnderBudget) {
    StructureCache cache(250);
    cache.insert("a", std::make_shared<FakeStructure>(100));
    cache.insert("b", std::make_shared<FakeStructure>(100));
    cache.lookup("a");  // a is now more recent than b
    cache.insert("c", std::make_shared<FakeStructure>(100));
    EXPECT_NE(cache.lookup("a"), nullptr);
    EXPECT_EQ(cache.lookup("b"), nullptr);
    EXPECT_NE(cache.lookup("c"), nullptr);
    EXPECT_LE(cache.totalBytes(), 250u);
}

TEST(StructureCache, KeepsStructuresInUse) {
    StructureCache cache(150);
    auto held = std::make_shared<FakeStructure>(100);
    cache.insert("held", held);
    cache.insert("other", std::make_shared<FakeStructure>(100));
    EXPECT_NE(cache.lookup("held"), nullptr);  // referenced, so not evicted
}

TEST(StructureCache, ErasesByPrefix) {
    StructureCache cache;
    cache.insert("volume/1/a", std::make_shared<FakeStructure>(1));
    cache.insert("volume/1/b", std::make_shared<FakeStructure>(1));
    cache.insert("volume/2/a", std::make_shared<FakeStructure>(1));
    cache.eraseWithPrefix("volume/1/");
    EXPECT_EQ(cache.entries().size(), 1u);
}

TEST(StructureCache, FailedBuildCachesNothing) {
    StructureCache cache;
    auto r = cache.getOrBuild<FakeStructure>(
        "x", []() -> Result<std::shared_ptr<FakeStructure>> { return makeError("nope"); });
    EXPECT_FALSE(r);
    EXPECT_EQ(cache.lookup("x"), nullptr);
}

}  // namespace
}  // namespace obscura
