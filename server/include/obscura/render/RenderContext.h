#pragma once
// What a method sees while drawing one frame: the scene, the structures it
// asks for (built on first use and cached), shared programs, and a record of
// the structures it touched, for memory reports.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/gpu/GlProgram.h"
#include "obscura/render/BackgroundTasks.h"
#include "obscura/render/Scene.h"
#include "obscura/render/StructureCache.h"
#include "obscura/render/StructureKey.h"

namespace obscura {

class VolumeTexture;
class GradientVolume;
class BrickGrid;
class OccupancyGrid;
class TransferFunctionTexture;

struct StructureUse {
    std::string key;
    std::size_t bytes;
};

class ProgramCache {
  public:
    // Compiled once per (stages, defines) and kept for the renderer's life.
    Result<const GlProgram*> get(std::initializer_list<ShaderStage> stages,
                                 std::span<const ShaderDefine> defines = {});

  private:
    std::map<std::string, GlProgram> mPrograms;
};

class RenderContext {
  public:
    RenderContext(const Scene& scene, StructureCache& cache, ProgramCache& programs);

    const Scene& scene() const { return mScene; }
    ProgramCache& programs() { return mPrograms; }
    StructureCache& cache() { return mCache; }

    // Sample step in world mm and as a ratio of the reference step (1 voxel).
    float stepWorld() const;
    double stepRatio() const { return mScene.settings.stepVoxels; }

    Result<std::shared_ptr<VolumeTexture>> volumeTexture();
    Result<std::shared_ptr<GradientVolume>> gradientVolume();
    // The gradient volume as a frame may wait for it: under a structure
    // budget (Scene::settings.structureBudgetMs) a volume above
    // GRADIENT_STEPS_MIN_VOXELS has it built in steps (GradientBuild),
    // advanced by the budget when `advance` (a frame's first band); `volume`
    // is null until the build is complete. Otherwise built whole.
    struct GradientInSteps {
        std::shared_ptr<GradientVolume> volume;
        double progress = 1.0;  // of the build, 0..1
    };
    Result<GradientInSteps> gradientVolumeInSteps(bool advance);
    std::shared_ptr<BrickGrid> brickGrid();
    // The TF table with opacity corrected to the ray step.
    std::shared_ptr<TransferFunctionTexture> transferFunctionTexture();
    // The TF table at its reference step (one voxel), for passes that correct
    // opacity to their own segment lengths (AO rays, light propagation, SAT
    // occlusion).
    std::shared_ptr<TransferFunctionTexture> voxelStepTransferFunctionTexture();
    std::shared_ptr<OccupancyGrid> occupancyGrid();

    // The process's shared background services (null: none; methods fall
    // back to synchronous work) and the session the frame is for: who waits
    // for the background work it starts or joins.
    void setBackgroundServices(const BackgroundServices* services, std::uint64_t requester) {
        mServices = services;
        mRequester = requester;
    }
    const BackgroundServices* backgroundServices() const { return mServices; }
    std::uint64_t requester() const { return mRequester; }
    // A method that drew its fallback while its preprocessing runs (or after
    // it failed) records the task, for the render service (Frame::pendingTask).
    void notePendingTask(PendingTask task) { mPendingTask = std::move(task); }
    const std::optional<PendingTask>& pendingTask() const { return mPendingTask; }

    // A viewport-sized scratch structure built by T::create(width, height),
    // cached per size (so interactive and full resolution frames keep one
    // each) under the key `declaration` gives it, and recorded as used.
    template <typename T>
    Result<std::shared_ptr<T>> viewportScratch(std::string_view kind,
                                               const StructureDeclaration& declaration, int width,
                                               int height) {
        const std::string key = StructureKey(mScene, kind, declaration, REWRITTEN_EACH_FRAME)
                                    .viewport(width, height)
                                    .str();
        auto result = mCache.getOrBuild<T>(
            key, [&]() -> Result<std::shared_ptr<T>> { return T::create(width, height); });
        if (result) noteUse(key, (*result)->memoryBytes());
        return result;
    }

    // Records a structure as used by this frame (the accessors above do it).
    void noteUse(const std::string& key, std::size_t bytes);
    const std::vector<StructureUse>& used() const { return mUsed; }
    std::size_t usedBytes() const;

    void drawFullscreenTriangle();

    // A sweep drawn in ranges (Scene::sweep): the method's steps in all and
    // how many are drawn once this range is; the frame is read back only
    // when that is all of them. Also stats sweepSteps and sweepDone.
    void noteSweep(int steps, int done) {
        mSweepUnfinished = done < steps;
        setStat("sweepSteps", steps);
        setStat("sweepDone", done);
    }
    bool sweepUnfinished() const { return mSweepUnfinished; }

    // Method-specific figures for this frame (e.g. a progressive method's
    // sample count and standard error); copied into Frame::stats.
    void setStat(const std::string& name, double value) { mStats[name] = value; }
    const std::map<std::string, double>& stats() const { return mStats; }
    // A progressive method's per-pixel standard error; copied into
    // Frame::standardError.
    void setStandardError(std::shared_ptr<const std::vector<float>> perPixel) {
        mStandardError = std::move(perPixel);
    }
    const std::shared_ptr<const std::vector<float>>& standardError() const {
        return mStandardError;
    }
    // The method drew work but no image (Scene::imageOnBatchEnd): the frame
    // is not read back.
    void skipImage() { mImageSkipped = true; }
    bool imageSkipped() const { return mImageSkipped; }

  private:
    std::shared_ptr<TransferFunctionTexture> transferFunctionTextureFor(
        const StructureDeclaration& declaration, double stepRatio);

    const Scene& mScene;
    StructureCache& mCache;
    ProgramCache& mPrograms;
    std::vector<StructureUse> mUsed;
    std::map<std::string, double> mStats;
    std::shared_ptr<const std::vector<float>> mStandardError;
    GlVertexArray mEmptyVao;
    const BackgroundServices* mServices = nullptr;
    std::uint64_t mRequester = 0;
    std::optional<PendingTask> mPendingTask;
    bool mImageSkipped = false;
    bool mSweepUnfinished = false;
};

}  // namespace obscura
