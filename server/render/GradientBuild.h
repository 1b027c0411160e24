#pragma once
// The gradient volume built in steps (docs/methods/baselines.md, "Gradients
// built in steps"): boxes of rows dispatched, each waited for, until a
// deadline, over as many calls as it takes. Built whole, a large volume's
// gradient held the GL thread that every session shares for seconds on a
// CPU rasteriser (2 s for 400^3 on llvmpipe); frames meanwhile take the
// gradient on the fly, which gives the same image. GradientVolume::build
// is this build run in one call.
#include <chrono>
#include <memory>
#include <optional>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/GradientVolume.h"
#include "render/VolumeTexture.h"

namespace obscura {

class ProgramCache;

// Gradient volumes of more voxels are built in steps under a structure
// budget (RenderContext::gradientVolumeInSteps): about 0.5 s whole on
// llvmpipe at this size, milliseconds on a GPU.
constexpr std::size_t GRADIENT_STEPS_MIN_VOXELS = std::size_t{1} << 24;

class GradientBuild : public GpuStructure {
  public:
    using Clock = std::chrono::steady_clock;

    // Allocates the volume's texture (its whole size, so the build counts
    // against the GPU budget from the start); nothing is computed yet.
    static Result<std::shared_ptr<GradientBuild>> begin(const VolumeTexture& volume);

    // Dispatches boxes in order until all are done or `deadline` has passed
    // (checked after each box, which is waited for: at least one box per
    // call, so every call makes progress). No deadline: all of them.
    Status advance(ProgramCache& programs, const VolumeTexture& volume,
                   std::optional<Clock::time_point> deadline = std::nullopt);

    bool done() const { return mNextBox >= mBoxes; }
    double progress() const { return mBoxes ? static_cast<double>(mNextBox) / mBoxes : 1.0; }
    int boxes() const { return mBoxes; }
    // The volume, once done(); the build holds nothing afterwards.
    std::shared_ptr<GradientVolume> finish();

    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    std::size_t mBytes = 0;
    glm::ivec3 mDims{0};
    bool mWide = false;   // RGBA16 (data wider than 8 bits), else RGBA8
    int mRowsPerBox = 0;  // a box: all columns, this many rows, BOX_SLICES slices
    int mBoxesPerSlab = 0;
    int mBoxes = 0;
    int mNextBox = 0;
};

}  // namespace obscura
