#pragma once
// Which brick each slot of the GPU brick atlas holds, and when a frame last
// used it: slots are handed out free first, then least recently used.
// Slots used by the current frame and pinned slots are never taken. Plain
// CPU bookkeeping (the GL side is BrickAtlas), so it is tested on its own.
#include <cstdint>
#include <optional>
#include <vector>

namespace obscura {

class BrickSlotLru {
  public:
    static constexpr std::uint64_t NO_BRICK = ~std::uint64_t{0};

    explicit BrickSlotLru(std::uint32_t slots);

    struct Acquired {
        std::uint32_t slot = 0;
        std::uint64_t evicted = NO_BRICK;  // the brick the slot held before
    };
    // A slot for `brick`, marked used in `frame`; nullopt when every slot is
    // pinned or used in `frame`. O(slots): the atlas holds a few thousand.
    std::optional<Acquired> acquire(std::uint64_t brick, std::uint64_t frame, bool pinned = false);
    void touch(std::uint32_t slot, std::uint64_t frame);
    // More slots (the atlas grew): the new ones are free, the old keep
    // their bricks and times. Never fewer.
    void grow(std::uint32_t slots);

    std::uint32_t slots() const { return static_cast<std::uint32_t>(mBrick.size()); }
    std::uint32_t used() const { return mUsed; }
    std::uint64_t brickIn(std::uint32_t slot) const { return mBrick[slot]; }
    std::uint64_t evictions() const { return mEvictions; }
    std::uint32_t pinned() const { return mPinnedCount; }

  private:
    std::vector<std::uint64_t> mBrick;
    std::vector<std::uint64_t> mLastUsed;
    std::vector<bool> mPinned;
    std::uint32_t mUsed = 0;  // slots handed out; free slots are [mUsed, slots)
    std::uint32_t mPinnedCount = 0;
    std::uint64_t mEvictions = 0;
};

}  // namespace obscura
