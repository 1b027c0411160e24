#include "render/bricks/BrickPool.h"

#include <algorithm>
#include <cmath>

#include "bricked_page.glsl"
#include "obscura/render/BrickedVolume.h"
#include "obscura/util/BrickStreamStats.h"
#include "render/ShaderBindings.h"
#include "render/bricks/BrickAddress.h"

namespace obscura {

BrickPool::BrickPool(std::shared_ptr<BrickedVolume> volume, BrickAtlas atlas, BrickPageTable pages,
                     BrickFeedback feedback, BrickCells cells, const BrickPoolOptions& options)
    : mVolume(std::move(volume)),
      mAtlas(std::move(atlas)),
      mPages(std::move(pages)),
      mFeedback(std::move(feedback)),
      mCells(std::move(cells)),
      mLru(mAtlas.slotCount()),
      mOptions(options) {
    const std::uint64_t count = mVolume->geometry().brickCount();
    mSlotOf.assign(count, NO_SLOT);
    mEmpty.assign(count, 0);
    mNeeded.assign(count, 0);
    mFinalEntry.assign(count, BRICK_PAGE_MISSING);
    const ValueRange range = mVolume->valueRange();
    const double span = range.max > range.min ? range.max - range.min : 1.0;
    // f = (stored - min) / span, stored = texel * texelScale - texelOffset.
    mValueScale = static_cast<float>(mAtlas.texelScale() / span);
    mValueBias = static_cast<float>((-mAtlas.texelOffset() - range.min) / span);
}

Result<std::shared_ptr<BrickPool>> BrickPool::create(std::shared_ptr<BrickedVolume> volume,
                                                     const BrickPoolOptions& options) {
    const PyramidGeometry& g = volume->geometry();
    const PyramidLevel& top = g.levels.back();
    const auto topBricks = static_cast<std::uint32_t>(top.bricks.x * top.bricks.y * top.bricks.z);
    // The pinned coarsest level plus room to refine.
    auto atlas = BrickAtlas::create(g.type, g.brickSize, options.atlasBytes,
                                    options.initialAtlasBytes, topBricks + 2);
    if (!atlas) return atlas.error();
    auto pages = BrickPageTable::create(g);
    if (!pages) return pages.error();
    auto feedback = BrickFeedback::create(g.brickCount());
    if (!feedback) return feedback.error();
    auto cells =
        BrickCells::create(g.brickCount(), atlas->slotCount(), g.type, g.brickSize, g.apron);
    if (!cells) return cells.error();
    std::shared_ptr<BrickPool> pool(new BrickPool(volume, std::move(*atlas), std::move(*pages),
                                                  std::move(*feedback), std::move(*cells),
                                                  options));
    pool->mDrawLevel = static_cast<int>(g.levels.size()) - 1;
    // The coarsest level, whatever the TF: what every sample falls back to.
    for (std::uint64_t i = top.firstBrick; i < g.brickCount(); ++i) {
        if (volume->file().record(i).flags & BRICK_CONSTANT) continue;
        const BrickAddress a = brickAddress(g, i);
        auto data = volume->cache().brick(a.level, a.brick);
        if (!data) return data.error();
        if (Status s = pool->uploadBrick(i, **data, true); !s) return s.error();
    }
    pool->mLoader =
        std::make_unique<BrickLoader>(volume, options.loaderThreads, options.loaderPending);
    return pool;
}

std::size_t BrickPool::memoryBytes() const {
    return mAtlas.memoryBytes() + mPages.memoryBytes() + mFeedback.memoryBytes() +
           mCells.memoryBytes();
}

std::uint32_t BrickPool::constantEntry(double value) const {
    const double texel = std::clamp(mAtlas.texelOf(value), 0.0, 1.0);
    return BRICK_PAGE_CONSTANT | static_cast<std::uint32_t>(std::lround(texel * 65535.0));
}

std::uint32_t BrickPool::pageEntry(std::uint64_t brick, int level) const {
    const BrickRecord& r = mVolume->file().record(brick);
    const std::uint32_t empty = mEmpty[brick] ? BRICK_PAGE_EMPTY : 0u;
    if ((r.flags & BRICK_CONSTANT) || !mNeeded[brick]) return constantEntry(r.min) | empty;
    if (mSlotOf[brick] != NO_SLOT) {
        const glm::uvec3 s = mAtlas.slotCoordinates(mSlotOf[brick]);
        return BRICK_PAGE_RESIDENT | static_cast<std::uint32_t>(level) << BRICK_PAGE_LEVEL_SHIFT |
               s.x | s.y << BRICK_PAGE_SLOT_BITS | s.z << (2 * BRICK_PAGE_SLOT_BITS) | empty;
    }
    return BRICK_PAGE_MISSING | empty;
}

void BrickPool::refreshPages() {
    // Coarse to fine, so a missing brick takes its parent's final entry
    // (bricks nest: brick b of level l lies in brick b / 2 of level l + 1).
    const PyramidGeometry& g = mVolume->geometry();
    for (int l = static_cast<int>(g.levels.size()) - 1; l >= 0; --l) {
        const glm::ivec3 n = g.levels[static_cast<std::size_t>(l)].bricks;
        const bool coarsest = l + 1 == static_cast<int>(g.levels.size());
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    const std::uint64_t i = g.brickIndex(l, {x, y, z});
                    std::uint32_t entry = pageEntry(i, l);
                    if (!(entry & (BRICK_PAGE_RESIDENT | BRICK_PAGE_CONSTANT)) && !coarsest) {
                        const std::uint32_t parent =
                            mFinalEntry[g.brickIndex(l + 1, glm::ivec3(x, y, z) / 2)];
                        entry = (parent & ~BRICK_PAGE_EMPTY) | BRICK_PAGE_FALLBACK |
                                (entry & BRICK_PAGE_EMPTY);
                    }
                    mFinalEntry[i] = entry;
                    mPages.set(i, entry);
                }
    }
    mPagesStale = false;
}

Status BrickPool::uploadBrick(std::uint64_t brick, std::span<const std::byte> data, bool pinned) {
    if (mSlotOf[brick] != NO_SLOT) return {};  // arrived twice
    growIfFull();
    auto acquired = mLru.acquire(brick, mFrame, pinned);
    if (!acquired) return makeError("BrickPool: every slot is in use by this frame");
    if (acquired->evicted != BrickSlotLru::NO_BRICK) {
        mSlotOf[acquired->evicted] = NO_SLOT;
        mCells.evict(acquired->slot);
    }
    mAtlas.upload(acquired->slot, data);
    mCells.upload(acquired->slot, brick, data, mVisibility);
    mSlotOf[brick] = acquired->slot;
    mPagesStale = true;
    ++mUploads;
    return {};
}

void BrickPool::growIfFull() {
    // A free slot before any eviction, as a pool allocated whole would have:
    // slots are handed out in the same order, so the images are the same.
    if (mLru.used() < mLru.slots() || mAtlas.slotCount() >= mAtlas.capacity()) return;
    // A failed allocation leaves the atlas as it is (now its capacity): the
    // LRU evicts instead.
    if (!mAtlas.grow(mLru.slots() + 1)) return;
    mLru.grow(mAtlas.slotCount());
    mCells.growSlots(mAtlas.slotCount());
}

void BrickPool::classify(const std::vector<glm::vec4>& tfTable) {
    mVisibility = TfVisibility(tfTable, mVolume->valueRange());
    for (std::uint64_t i = 0; i < mEmpty.size(); ++i) {
        const BrickRecord& r = mVolume->file().record(i);
        mEmpty[i] = mVisibility.empty(r.min, r.max);
    }
    markNeeded();
    mPagesStale = true;
    mCells.classify(mVisibility);
}

void BrickPool::markNeeded() {
    const PyramidGeometry& g = mVolume->geometry();
    mNeededPerLevel.assign(g.levels.size(), 0);
    for (std::size_t l = 0; l < g.levels.size(); ++l) {
        const glm::ivec3 n = g.levels[l].bricks;
        for (int z = 0; z < n.z; ++z)
            for (int y = 0; y < n.y; ++y)
                for (int x = 0; x < n.x; ++x) {
                    const std::uint64_t i = g.brickIndex(static_cast<int>(l), {x, y, z});
                    bool near = !mEmpty[i];
                    for (int dz = -1; dz <= 1 && !near; ++dz)
                        for (int dy = -1; dy <= 1 && !near; ++dy)
                            for (int dx = -1; dx <= 1 && !near; ++dx) {
                                const glm::ivec3 b(x + dx, y + dy, z + dz);
                                if (glm::any(glm::lessThan(b, glm::ivec3(0))) ||
                                    glm::any(glm::greaterThanEqual(b, n)))
                                    continue;
                                near = !mEmpty[g.brickIndex(static_cast<int>(l), b)];
                            }
                    const bool constant = mVolume->file().record(i).flags & BRICK_CONSTANT;
                    mNeeded[i] = near && !constant;
                    mNeededPerLevel[l] += mNeeded[i];
                }
    }
}

Status BrickPool::prepareFrame(const std::vector<glm::vec4>& tfTable, const std::string& tfKey) {
    ++mFrame;
    if (tfKey != mTfKey) {
        classify(tfTable);
        mTfKey = tfKey;
    }
    mUploadedThisFrame = 0;
    const auto ready =
        mLoader->takeReady(static_cast<std::size_t>(std::max(mOptions.uploadsPerFrame, 0)));
    for (const LoadedBrick& b : ready) {
        if (!mNeeded[b.index]) continue;  // the TF changed while it loaded
        if (!uploadBrick(b.index, *b.data, false)) break;
        ++mUploadedThisFrame;
    }
    if (mPagesStale) refreshPages();
    mPages.flush();
    mCells.flush();
    mFeedback.clear();
    return {};
}

int BrickPool::fittingLevel(int wanted) const {
    const int levels = static_cast<int>(mNeededPerLevel.size());
    const std::uint64_t room = mAtlas.capacity() - mLru.pinned();
    for (int l = std::clamp(wanted, 0, levels - 1); l < levels - 1; ++l)
        if (mNeededPerLevel[static_cast<std::size_t>(l)] <= room) return l;
    return levels - 1;
}

glm::vec3 levelScale(const PyramidGeometry& geometry, int level) {
    return glm::vec3(geometry.levels.front().dims) / std::ldexp(1.0f, level);
}

int BrickPool::drawLevel(int target) {
    if (target >= mDrawLevel)
        mDrawLevel = target;
    else if (mLastComplete)
        --mDrawLevel;
    return mDrawLevel;
}

void BrickPool::bind(const GlProgram& p, int level) const {
    const PyramidGeometry& g = mVolume->geometry();
    glBindTextureUnit(BINDING_BRICK_ATLAS, mAtlas.texture().id());
    glBindTextureUnit(BINDING_BRICK_PAGES, mPages.texture().id());
    mFeedback.bind();
    mCells.bind();
    p.set("uBrickLevel", level);
    p.set("uFrameBrickScale", levelScale(g, level) / static_cast<float>(g.interior()));
    p.set("uFrameLastBrick", g.levels[static_cast<std::size_t>(level)].bricks - 1);
    p.set("uBrickLevels", static_cast<int>(g.levels.size()));
    for (std::size_t l = 0; l < g.levels.size(); ++l) {
        const std::string i = "[" + std::to_string(l) + "]";
        p.set("uLevelScale" + i, levelScale(g, static_cast<int>(l)));
        p.set("uLevelBricks" + i, g.levels[l].bricks);
        p.set("uLevelPageZ" + i, mPages.levelPageZ(static_cast<int>(l)));
        glProgramUniform1ui(p.id(), p.uniform("uLevelFirstBrick" + i),
                            static_cast<GLuint>(g.levels[l].firstBrick));
    }
    p.set("uBrickInterior", g.interior());
    p.set("uBrickApron", g.apron);
    p.set("uSlotSize", static_cast<float>(mAtlas.brickSize()));
    p.set("uInvAtlasSize", 1.0f / glm::vec3(mAtlas.texels()));
    glProgramUniform1ui(p.id(), p.uniform("uFeedbackWords"), mFeedback.words());
}

void BrickPool::unbind() const {
    mFeedback.unbind();
    mCells.unbind();
}

void BrickPool::touchAncestor(std::uint64_t brick) {
    const PyramidGeometry& g = mVolume->geometry();
    BrickAddress a = brickAddress(g, brick);
    while (a.level + 1 < static_cast<int>(g.levels.size())) {
        a = {a.level + 1, a.brick / 2};
        const std::uint32_t slot = mSlotOf[g.brickIndex(a.level, a.brick)];
        if (slot != NO_SLOT) {
            mLru.touch(slot, mFrame);
            return;
        }
    }
}

BrickPool::~BrickPool() {
    BrickStreamStats::process().noteResident(-mReportedResident);
}

BrickFrameReport BrickPool::finishFrame() {
    BrickFeedbackReport feedback = mFeedback.read(mOptions.requestsPerFrame);
    for (std::uint64_t b : feedback.used)
        if (mSlotOf[b] != NO_SLOT) mLru.touch(mSlotOf[b], mFrame);
    // A missing brick's rays sampled its nearest resident ancestor.
    for (std::uint64_t b : feedback.missing) touchAncestor(b);
    // Only bricks that can be resident: the GPU's bits are not trusted.
    std::erase_if(feedback.missing,
                  [&](std::uint64_t b) { return !mNeeded[b] || mSlotOf[b] != NO_SLOT; });
    mLoader->request(feedback.missing);
    BrickFrameReport report;
    mLastComplete = feedback.missingTotal == 0;
    report.missing = feedback.missingTotal;
    report.pending = mLoader->pending();
    report.uploaded = mUploadedThisFrame;
    // The process's figures (get_stats, /metrics).
    BrickStreamStats& stats = BrickStreamStats::process();
    const auto resident = static_cast<std::int64_t>(std::uint64_t{residentBricks()} *
                                                    mVolume->geometry().brickBytes());
    stats.noteResident(resident - mReportedResident);
    mReportedResident = resident;
    stats.noteFrame(report.uploaded, feedback.used.size(), feedback.missingTotal);
    return report;
}

}  // namespace obscura
