#pragma once
// Decompressed bricks of a pyramid in host memory, least-recently-used under
// a byte budget: the CPU-side stage between the disk cache and a GPU brick
// pool. Thread-safe; a brick is read outside the lock, so loads of different
// bricks overlap (two threads missing the same brick both read it, and one
// copy is kept).
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <unordered_map>
#include <vector>

#include "obscura/bricks/PyramidFile.h"

namespace obscura {

using BrickData = std::shared_ptr<const std::vector<std::byte>>;

class BrickCache {
  public:
    BrickCache(std::shared_ptr<const PyramidFile> file, std::size_t budgetBytes);

    // Brick `brick` of `level` (brick coordinates within the level).
    Result<BrickData> brick(int level, glm::ivec3 brick);

    std::size_t residentBytes() const;
    std::size_t budgetBytes() const { return mBudget; }
    std::uint64_t hits() const;
    std::uint64_t misses() const;
    std::uint64_t evictions() const;

  private:
    struct Entry {
        std::uint64_t index;
        BrickData data;
    };
    void insertLocked(std::uint64_t index, BrickData data);

    std::shared_ptr<const PyramidFile> mFile;
    std::size_t mBudget;
    mutable std::mutex mMutex;
    std::list<Entry> mLru;  // front: most recent
    std::unordered_map<std::uint64_t, std::list<Entry>::iterator> mIndex;
    std::size_t mResident = 0;
    std::uint64_t mHits = 0;
    std::uint64_t mMisses = 0;
    std::uint64_t mEvictions = 0;
};

}  // namespace obscura
