// The CPU bookkeeping of the GPU brick pool: slot replacement and brick
// addressing (docs/large-volumes.md, "Rendering bricked volumes").
#include <gtest/gtest.h>

#include "render/bricks/BrickAddress.h"
#include "render/bricks/BrickSlotLru.h"

namespace obscura {
namespace {

TEST(BrickSlotLru, HandsOutFreeSlotsFirst) {
    BrickSlotLru lru(3);
    for (std::uint32_t i = 0; i < 3; ++i) {
        auto a = lru.acquire(100 + i, 1);
        ASSERT_TRUE(a);
        EXPECT_EQ(a->slot, i);
        EXPECT_EQ(a->evicted, BrickSlotLru::NO_BRICK);
    }
    EXPECT_EQ(lru.used(), 3u);
    EXPECT_EQ(lru.evictions(), 0u);
}

TEST(BrickSlotLru, EvictsTheLeastRecentlyUsed) {
    BrickSlotLru lru(3);
    for (std::uint64_t b = 0; b < 3; ++b) ASSERT_TRUE(lru.acquire(b, 1));
    lru.touch(0, 2);
    lru.touch(2, 3);
    auto a = lru.acquire(7, 4);  // slot 1 was last used in frame 1
    ASSERT_TRUE(a);
    EXPECT_EQ(a->slot, 1u);
    EXPECT_EQ(a->evicted, 1u);
    EXPECT_EQ(lru.brickIn(1), 7u);
    EXPECT_EQ(lru.evictions(), 1u);
}

TEST(BrickSlotLru, NeverTakesPinnedSlotsOrSlotsOfTheCurrentFrame) {
    BrickSlotLru lru(2);
    ASSERT_TRUE(lru.acquire(0, 1, true));
    ASSERT_TRUE(lru.acquire(1, 5));
    EXPECT_FALSE(lru.acquire(2, 5));  // slot 1 is this frame's, slot 0 pinned
    auto a = lru.acquire(2, 6);
    ASSERT_TRUE(a);
    EXPECT_EQ(a->slot, 1u);
    EXPECT_EQ(lru.pinned(), 1u);
}

// The atlas grew: old slots keep their bricks, new ones are handed out
// before anything is evicted.
TEST(BrickSlotLru, GrowingAddsFreeSlotsAndKeepsTheOldOnes) {
    BrickSlotLru lru(2);
    ASSERT_TRUE(lru.acquire(10, 1, true));
    ASSERT_TRUE(lru.acquire(11, 1));
    lru.grow(4);
    EXPECT_EQ(lru.slots(), 4u);
    for (std::uint32_t i = 2; i < 4; ++i) {
        auto a = lru.acquire(20 + i, 2);
        ASSERT_TRUE(a);
        EXPECT_EQ(a->slot, i);
        EXPECT_EQ(a->evicted, BrickSlotLru::NO_BRICK);
    }
    EXPECT_EQ(lru.brickIn(0), 10u);
    EXPECT_EQ(lru.brickIn(1), 11u);
    EXPECT_EQ(lru.evictions(), 0u);
    lru.grow(3);  // never shrinks
    EXPECT_EQ(lru.slots(), 4u);
    auto a = lru.acquire(30, 3);  // full: the least recently used unpinned slot
    ASSERT_TRUE(a);
    EXPECT_EQ(a->slot, 1u);
    EXPECT_EQ(lru.pinned(), 1u);
}

TEST(BrickAddress, InvertsBrickIndexOnEveryLevel) {
    auto g = PyramidGeometry::make({300, 130, 70}, ScalarType::UInt16);
    ASSERT_TRUE(g);
    ASSERT_GE(g->levels.size(), 3u);
    for (std::uint64_t i = 0; i < g->brickCount(); ++i) {
        const BrickAddress a = brickAddress(*g, i);
        EXPECT_EQ(g->brickIndex(a.level, a.brick), i);
        EXPECT_TRUE(
            glm::all(glm::lessThan(a.brick, g->levels[static_cast<std::size_t>(a.level)].bricks)));
    }
}

}  // namespace
}  // namespace obscura
