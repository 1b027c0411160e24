#include "render/bricks/BrickSlotLru.h"

namespace obscura {

BrickSlotLru::BrickSlotLru(std::uint32_t slots)
    : mBrick(slots, NO_BRICK), mLastUsed(slots, 0), mPinned(slots, false) {}

std::optional<BrickSlotLru::Acquired> BrickSlotLru::acquire(std::uint64_t brick,
                                                            std::uint64_t frame, bool pinned) {
    Acquired result;
    if (mUsed < slots()) {
        result.slot = mUsed++;
    } else {
        bool found = false;
        for (std::uint32_t s = 0; s < slots(); ++s) {
            if (mPinned[s] || mLastUsed[s] >= frame) continue;
            if (!found || mLastUsed[s] < mLastUsed[result.slot]) result.slot = s;
            found = true;
        }
        if (!found) return std::nullopt;
        result.evicted = mBrick[result.slot];
        ++mEvictions;
    }
    mBrick[result.slot] = brick;
    mLastUsed[result.slot] = frame;
    if (pinned) {
        mPinned[result.slot] = true;
        ++mPinnedCount;
    }
    return result;
}

void BrickSlotLru::touch(std::uint32_t slot, std::uint64_t frame) {
    if (slot < slots() && mLastUsed[slot] < frame) mLastUsed[slot] = frame;
}

void BrickSlotLru::grow(std::uint32_t slots) {
    if (slots <= this->slots()) return;
    mBrick.resize(slots, NO_BRICK);
    mLastUsed.resize(slots, 0);
    mPinned.resize(slots, false);
}

}  // namespace obscura
