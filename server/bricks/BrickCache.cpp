#include "obscura/bricks/BrickCache.h"

#include "obscura/util/BrickStreamStats.h"

namespace obscura {

BrickCache::BrickCache(std::shared_ptr<const PyramidFile> file, std::size_t budgetBytes)
    : mFile(std::move(file)), mBudget(budgetBytes) {}

Result<BrickData> BrickCache::brick(int level, glm::ivec3 brick) {
    const PyramidGeometry& g = mFile->geometry();
    if (level < 0 || level >= static_cast<int>(g.levels.size()))
        return makeError("BrickCache::brick(): no level " + std::to_string(level));
    const glm::ivec3 bricks = g.levels[static_cast<std::size_t>(level)].bricks;
    if (glm::any(glm::lessThan(brick, glm::ivec3(0))) ||
        glm::any(glm::greaterThanEqual(brick, bricks)))
        return makeError("BrickCache::brick(): brick outside the level");
    const std::uint64_t index = g.brickIndex(level, brick);
    {
        std::lock_guard lock(mMutex);
        if (auto it = mIndex.find(index); it != mIndex.end()) {
            ++mHits;
            BrickStreamStats::process().noteCpuLookup(true);
            mLru.splice(mLru.begin(), mLru, it->second);
            return it->second->data;
        }
        ++mMisses;
        BrickStreamStats::process().noteCpuLookup(false);
    }
    auto data = std::make_shared<std::vector<std::byte>>(g.brickBytes());
    if (Status s = mFile->readBrick(index, *data); !s) return s.error();
    std::lock_guard lock(mMutex);
    if (auto it = mIndex.find(index); it != mIndex.end()) return it->second->data;
    insertLocked(index, data);
    return BrickData(data);
}

void BrickCache::insertLocked(std::uint64_t index, BrickData data) {
    mResident += data->size();
    mLru.push_front({index, std::move(data)});
    mIndex[index] = mLru.begin();
    // The brick just loaded stays even over budget: the caller holds it.
    while (mResident > mBudget && mLru.size() > 1) {
        const Entry& victim = mLru.back();
        mResident -= victim.data->size();
        mIndex.erase(victim.index);
        mLru.pop_back();
        ++mEvictions;
    }
}

std::size_t BrickCache::residentBytes() const {
    std::lock_guard lock(mMutex);
    return mResident;
}

std::uint64_t BrickCache::hits() const {
    std::lock_guard lock(mMutex);
    return mHits;
}

std::uint64_t BrickCache::misses() const {
    std::lock_guard lock(mMutex);
    return mMisses;
}

std::uint64_t BrickCache::evictions() const {
    std::lock_guard lock(mMutex);
    return mEvictions;
}

}  // namespace obscura
