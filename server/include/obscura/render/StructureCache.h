#pragma once
// Owns every GPU structure (volume textures, gradient volumes, occupancy
// grids, ...), keyed by what invalidates it, shared between sessions with
// equal keys, evicted least-recently-used under a memory budget. Nothing is
// built unless a method asks for it (DESIGN.md "model no more than a scene needs").
#include <cstdint>
#include <functional>
#include <list>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "obscura/util/Result.h"
#include "obscura/util/StructureCacheStats.h"

namespace obscura {

class Volume;

class GpuStructure {
  public:
    virtual ~GpuStructure() = default;
    virtual std::size_t memoryBytes() const = 0;  // GPU memory held
};

struct CacheEntryInfo {
    std::string key;
    std::size_t bytes;
    bool inUse;  // referenced outside the cache
};

class StructureCache {
  public:
    explicit StructureCache(std::size_t budgetBytes = std::size_t{2} << 30) {
        setBudgetBytes(budgetBytes);
    }

    // Returns the cached structure for `key` or builds it. Entries of another
    // type under the same key are a programming error.
    template <typename T>
    Result<std::shared_ptr<T>> getOrBuild(
        const std::string& key, const std::function<Result<std::shared_ptr<T>>()>& build) {
        if (auto found = lookup(key)) {
            auto typed = std::dynamic_pointer_cast<T>(found);
            if (typed) return typed;
        }
        auto built = build();
        if (!built) return built.error();
        insert(key, *built);
        return *built;
    }

    std::shared_ptr<GpuStructure> lookup(const std::string& key);
    void insert(const std::string& key, std::shared_ptr<GpuStructure> structure);
    void erase(const std::string& key);
    // Drops every entry whose key starts with `prefix` (e.g. a volume closed).
    void eraseWithPrefix(const std::string& prefix);
    void clear();

    std::size_t totalBytes() const;
    std::size_t budgetBytes() const { return mBudget; }
    void setBudgetBytes(std::size_t bytes);
    std::vector<CacheEntryInfo> entries() const;  // most recently used first
    std::uint64_t builds() const { return mBuilds; }
    // Resident bytes per structure kind (StructureKey's kind segment).
    std::map<std::string, std::size_t> bytesByKind() const;
    StructureCacheStats stats() const;

    // Remembers that `volume`, whose structures are keyed by `volumeId`, is
    // in use. Once every owner has let go of it (the volume was closed),
    // releaseClosedVolumes() erases its structures; returns how many
    // volumes it released.
    void noteVolume(std::uint64_t volumeId, const std::shared_ptr<const Volume>& volume);
    std::size_t releaseClosedVolumes();

  private:
    struct Entry {
        std::string key;
        std::shared_ptr<GpuStructure> structure;
    };
    void evictToBudget();

    std::list<Entry> mLru;  // front = most recent
    std::unordered_map<std::string, std::list<Entry>::iterator> mIndex;
    std::size_t mBudget = 0;
    std::uint64_t mBuilds = 0;
    std::uint64_t mHits = 0;
    std::uint64_t mMisses = 0;
    std::uint64_t mEvictions = 0;
    std::map<std::uint64_t, std::weak_ptr<const Volume>> mVolumes;
};

}  // namespace obscura
