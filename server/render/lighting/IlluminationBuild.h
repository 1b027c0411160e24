#pragma once
// lightvol's illumination volume built in steps (docs/methods/lightvol.md,
// "Builds in steps"): the propagations' slices are dispatched a few at a
// time until a deadline, over as many calls as it takes, and the blend
// runs once every slice is done. A fine light volume takes seconds on a
// CPU rasteriser; built whole it would hold the GL thread that every
// session shares. IlluminationVolume::build is this build run in one call.
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/lighting/IlluminationVolume.h"

namespace obscura {

class GlProgram;
class ProgramCache;

class IlluminationBuild {
  public:
    using Clock = std::chrono::steady_clock;

    // The build's grids and sweeps for a volume of `volumeDims` in a box of
    // `boxSize` mm; refused when a grid passes MAX_PROPAGATION_CELLS.
    // Allocates nothing: the temporaries come with the first advance().
    static Result<std::unique_ptr<IlluminationBuild>> plan(glm::ivec3 volumeDims, glm::vec3 boxSize,
                                                           float referenceStepMm,
                                                           const LightVolumeInputs& inputs,
                                                           std::uint64_t inputsKey);

    // Dispatches slices in order until all are done or `deadline` has passed
    // (checked after every few slices, each group waited for: at least one
    // group per call, so every call makes progress). No deadline: all of them.
    Status advance(ProgramCache& programs, const VolumeTexture& volume,
                   const TransferFunctionTexture& tfReference,
                   std::optional<Clock::time_point> deadline = std::nullopt);

    // Every slice propagated and blended into the result.
    bool done() const { return propagated() && mBlendNext >= mDims.z; }
    double progress() const;  // slices done (propagated, then blended) over all, 0..1

    // The volume, once done(): the prefilter of an interpolating lookup, if
    // any, runs now. The temporaries are released.
    Result<std::shared_ptr<IlluminationVolume>> finish(ProgramCache& programs);

    std::uint64_t inputsKey() const { return mInputsKey; }
    glm::ivec3 dims() const { return mDims; }
    // GPU memory of the temporaries the build holds, or will hold once it
    // has begun (RGBA16F or R16F propagations).
    std::size_t temporaryBytes() const { return mTemporaryBytes; }
    bool begun() const { return !mTextures.empty(); }
    int calls() const { return mCalls; }       // advance() calls so far
    double workMs() const { return mWorkMs; }  // their GL time
    Clock::time_point plannedAt() const { return mPlannedAt; }

  private:
    // One sweep of the propagate program through one temporary.
    struct Sweep {
        PropagationAxis axis;
        glm::ivec3 dims{0};
        bool luminanceOnly = false;  // the R16F transmittance program
        bool scattering = false;
        float subStepMm = 0.0f;
        int texture = 0;  // index into mTextures
    };

    bool propagated() const { return mNextSweep >= mSweeps.size(); }
    void allocate();
    // Steps of the propagation, then of the blend, until `outOfTime` says so.
    Status propagateSteps(ProgramCache& programs, const VolumeTexture& volume,
                          const TransferFunctionTexture& tfReference,
                          const std::function<bool()>& outOfTime);
    Status blendSteps(ProgramCache& programs, bool bounded, const std::function<bool()>& outOfTime);
    void bindBlend(const GlProgram& b) const;

    LightVolumeInputs mInputs;
    std::uint64_t mInputsKey = 0;
    glm::vec3 mBoxSize{1.0f};
    float mReferenceStepMm = 1.0f;
    glm::ivec3 mDims{0};
    std::vector<PropagationAxis> mPropagations;
    std::vector<Sweep> mSweeps;
    // Per face: the luminance temporaries, and the chroma ones when chroma
    // is subsampled (else the luminance ones carry the chroma too).
    std::vector<int> mLuminance;
    std::vector<int> mChroma;
    std::vector<GlTexture> mTextures;
    std::size_t mTemporaryBytes = 0;
    GlTexture mResult;  // the blend's target, from its first step
    std::size_t mNextSweep = 0;
    int mNextSlice = 0;
    int mBlendNext = 0;  // the next slice (z) of the grid to blend
    int mSlicesDone = 0;
    int mSlicesTotal = 0;
    double mWorkMs = 0.0;  // GL time of the calls so far, glFinish to glFinish
    int mCalls = 0;
    Clock::time_point mPlannedAt = Clock::now();
};

}  // namespace obscura
