#include "obscura/render/StructureCache.h"

#include "obscura/render/StructureKey.h"

namespace obscura {

std::shared_ptr<GpuStructure> StructureCache::lookup(const std::string& key) {
    auto it = mIndex.find(key);
    if (it == mIndex.end()) {
        ++mMisses;
        return nullptr;
    }
    ++mHits;
    mLru.splice(mLru.begin(), mLru, it->second);
    return it->second->structure;
}

void StructureCache::insert(const std::string& key, std::shared_ptr<GpuStructure> structure) {
    erase(key);
    mLru.push_front(Entry{key, std::move(structure)});
    mIndex[key] = mLru.begin();
    ++mBuilds;
    evictToBudget();
}

void StructureCache::erase(const std::string& key) {
    auto it = mIndex.find(key);
    if (it == mIndex.end()) return;
    mLru.erase(it->second);
    mIndex.erase(it);
}

void StructureCache::eraseWithPrefix(const std::string& prefix) {
    for (auto it = mLru.begin(); it != mLru.end();) {
        if (it->key.starts_with(prefix)) {
            mIndex.erase(it->key);
            it = mLru.erase(it);
        } else {
            ++it;
        }
    }
}

void StructureCache::clear() {
    mLru.clear();
    mIndex.clear();
}

std::size_t StructureCache::totalBytes() const {
    std::size_t total = 0;
    for (const Entry& e : mLru) total += e.structure->memoryBytes();
    return total;
}

void StructureCache::setBudgetBytes(std::size_t bytes) {
    mBudget = bytes;
    evictToBudget();
}

std::vector<CacheEntryInfo> StructureCache::entries() const {
    std::vector<CacheEntryInfo> out;
    for (const Entry& e : mLru)
        out.push_back({e.key, e.structure->memoryBytes(), e.structure.use_count() > 1});
    return out;
}

std::map<std::string, std::size_t> StructureCache::bytesByKind() const {
    std::map<std::string, std::size_t> out;
    for (const Entry& e : mLru) out[structureKind(e.key)] += e.structure->memoryBytes();
    return out;
}

StructureCacheStats StructureCache::stats() const {
    StructureCacheStats s;
    s.budgetBytes = mBudget;
    for (const auto& [kind, bytes] : bytesByKind()) {
        s.residentBytesByKind[kind] = bytes;
        s.residentBytes += bytes;
    }
    s.hits = mHits;
    s.misses = mMisses;
    s.evictions = mEvictions;
    return s;
}

void StructureCache::noteVolume(std::uint64_t volumeId,
                                const std::shared_ptr<const Volume>& volume) {
    mVolumes[volumeId] = volume;
}

std::size_t StructureCache::releaseClosedVolumes() {
    std::size_t released = 0;
    for (auto it = mVolumes.begin(); it != mVolumes.end();) {
        if (it->second.expired()) {
            eraseWithPrefix(StructureKey::volumePrefix(it->first));
            it = mVolumes.erase(it);
            ++released;
        } else {
            ++it;
        }
    }
    return released;
}

void StructureCache::evictToBudget() {
    // Least recently used first; structures still referenced by a frame in
    // flight stay (their memory is held anyway).
    std::size_t total = totalBytes();
    for (auto it = mLru.end(); total > mBudget && it != mLru.begin();) {
        --it;
        if (it->structure.use_count() > 1) continue;
        total -= it->structure->memoryBytes();
        ++mEvictions;
        mIndex.erase(it->key);
        it = mLru.erase(it);
    }
}

}  // namespace obscura
