#pragma once
// The GPU brick pool of one bricked volume (docs/large-volumes.md,
// "Rendering bricked volumes"): the atlas of brick slots, the page table of
// every level, the rays' feedback buffer and the background loader, tied
// together per frame:
//   prepareFrame  classify bricks under the TF (empty ones are never
//                 uploaded), upload bricks the loader finished (at most
//                 uploadsPerFrame), evicting least recently used slots;
//   bind          textures, buffer and uniforms for bricked_volume.glsl;
//   finishFrame   read the feedback: mark used slots, queue missing bricks.
// The coarsest level is uploaded when the pool is made and pinned, so every
// sample has a brick to fall back to. GL thread only (the loader's threads
// touch only the CPU cache).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlProgram.h"
#include "obscura/render/StructureCache.h"
#include "render/bricks/BrickAtlas.h"
#include "render/bricks/BrickCells.h"
#include "render/bricks/BrickFeedback.h"
#include "render/bricks/BrickLoader.h"
#include "render/bricks/BrickPageTable.h"
#include "render/bricks/BrickSlotLru.h"

namespace obscura {

class BrickedVolume;

// Level voxels per unit of texture coordinate: level-0 voxels / 2^level
// (bricked_volume.glsl, uLevelScale).
glm::vec3 levelScale(const PyramidGeometry& geometry, int level);

struct BrickPoolOptions {
    std::size_t atlasBytes = std::size_t{256} << 20;  // the most the atlas grows to
    // Allocated when the pool is made (at least the pinned level's slots);
    // the atlas grows from there as bricks arrive and no slot is free.
    std::size_t initialAtlasBytes = 0;
    int uploadsPerFrame = 64;
    std::size_t requestsPerFrame = 4096;  // missing bricks taken from one frame's feedback
    int loaderThreads = 2;
    std::size_t loaderPending = 1024;
};

struct BrickFrameReport {
    std::uint64_t missing = 0;  // bricks the frame wanted and did not have
    std::size_t pending = 0;    // requested, not yet uploaded
    std::size_t uploaded = 0;   // by this frame's prepareFrame
    bool complete() const { return missing == 0 && pending == 0; }
};

class BrickPool : public GpuStructure {
  public:
    static Result<std::shared_ptr<BrickPool>> create(std::shared_ptr<BrickedVolume> volume,
                                                     const BrickPoolOptions& options);
    ~BrickPool() override;  // its resident bricks leave BrickStreamStats

    // `tfTable`: the baked TF over f in [0, 1] of the volume's value range;
    // `tfKey` names it (a change reclassifies every brick).
    Status prepareFrame(const std::vector<glm::vec4>& tfTable, const std::string& tfKey);
    // The finest level at or above `wanted` whose visible bricks all fit
    // the atlas beside the pinned ones (after prepareFrame).
    int fittingLevel(int wanted) const;
    // The level this frame draws at, coarse to fine towards `target` (a
    // fittingLevel): a new pool starts at the coarsest level, which is
    // resident, and steps one level finer after each complete frame, so the
    // first frames are cheap and every frame is whole; a coarser target is
    // taken at once.
    int drawLevel(int target);
    void bind(const GlProgram& program, int level) const;
    void unbind() const;
    BrickFrameReport finishFrame();

    const BrickedVolume& volume() const { return *mVolume; }
    // f = texel * valueScale + valueBias over level 0's value range.
    float valueScale() const { return mValueScale; }
    float valueBias() const { return mValueBias; }
    // The slots the budget allows (the atlas grows up to them), and those
    // allocated now.
    std::uint32_t slotCount() const { return mAtlas.capacity(); }
    std::uint32_t allocatedSlots() const { return mAtlas.slotCount(); }
    std::uint32_t residentBricks() const { return mLru.used(); }
    std::uint64_t evictions() const { return mLru.evictions(); }
    std::uint64_t uploads() const { return mUploads; }
    std::size_t memoryBytes() const override;  // as allocated now

  private:
    BrickPool(std::shared_ptr<BrickedVolume> volume, BrickAtlas atlas, BrickPageTable pages,
              BrickFeedback feedback, BrickCells cells, const BrickPoolOptions& options);
    // The brick's own entry (bricked_page.glsl): resident, constant or missing.
    std::uint32_t pageEntry(std::uint64_t brick, int level) const;
    // Every brick's entry, a missing one's from its nearest ancestor.
    void refreshPages();
    void touchAncestor(std::uint64_t brick);
    std::uint32_t constantEntry(double value) const;
    Status uploadBrick(std::uint64_t brick, std::span<const std::byte> data, bool pinned);
    void growIfFull();
    void classify(const std::vector<glm::vec4>& tfTable);
    void markNeeded();

    static constexpr std::uint32_t NO_SLOT = ~std::uint32_t{0};
    std::shared_ptr<BrickedVolume> mVolume;
    BrickAtlas mAtlas;
    BrickPageTable mPages;
    BrickFeedback mFeedback;
    BrickCells mCells;
    TfVisibility mVisibility;  // the current TF's
    BrickSlotLru mLru;
    BrickPoolOptions mOptions;
    std::unique_ptr<BrickLoader> mLoader;
    std::vector<std::uint32_t> mSlotOf;  // per brick: its slot or NO_SLOT
    std::vector<std::uint8_t> mEmpty;    // per brick: transparent under the TF
    // Per brick: its voxels must be resident: not constant, and visible or
    // next to a visible brick (phong's gradient taps reach into it).
    std::vector<std::uint8_t> mNeeded;
    std::vector<std::uint64_t> mNeededPerLevel;
    std::vector<std::uint32_t> mFinalEntry;  // per brick: its entry in the page table
    bool mPagesStale = true;
    std::string mTfKey;
    std::uint64_t mFrame = 1;
    int mDrawLevel = 0;
    bool mLastComplete = false;  // the first frame draws the coarsest level
    std::uint64_t mUploads = 0;
    std::size_t mUploadedThisFrame = 0;
    std::int64_t mReportedResident = 0;  // bytes in BrickStreamStats
    float mValueScale = 1.0f;
    float mValueBias = 0.0f;
};

}  // namespace obscura
