#include "render/lighting/IlluminationBuild.h"

#include <algorithm>
#include <string>

#include "obscura/render/RenderContext.h"
#include "render/ShaderBindings.h"
#include "render/lighting/LightPropagation.h"

namespace obscura {

using namespace light_propagation;

namespace {

double millisecondsSince(IlluminationBuild::Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(IlluminationBuild::Clock::now() - start)
        .count();
}

std::string describe(glm::ivec3 d) {
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

}  // namespace

Result<std::unique_ptr<IlluminationBuild>> IlluminationBuild::plan(glm::ivec3 volumeDims,
                                                                   glm::vec3 boxSize,
                                                                   float referenceStepMm,
                                                                   const LightVolumeInputs& inputs,
                                                                   std::uint64_t inputsKey) {
    auto build = std::unique_ptr<IlluminationBuild>(new IlluminationBuild());
    IlluminationBuild& b = *build;
    b.mInputs = inputs;
    b.mInputsKey = inputsKey;
    b.mBoxSize = boxSize;
    b.mReferenceStepMm = referenceStepMm;
    b.mDims = illuminationDims(volumeDims, boxSize, inputs.resolution, inputs.isotropicCells);
    // Supersampled: propagated on a grid twice as fine per axis, each cell
    // then the mean of its 2^3 fine cells (one trilinear fetch at its centre
    // in the blend): a cell average, not a point sample, of the light.
    const glm::ivec3 dPropagation = b.mDims * (inputs.supersampled ? 2 : 1);
    const glm::dvec3 cells(dPropagation);
    if (cells.x * cells.y * cells.z > IlluminationVolume::MAX_PROPAGATION_CELLS)
        return makeError("lightvol: a propagation grid of " + describe(dPropagation) +
                         " cells exceeds 2^27; lower resolution or turn supersampled off");
    b.mPropagations = choosePropagationAxes(inputs, boxSize);

    // Chroma subsampling (paper 4.1): the chromaticity at resolution / g_cs,
    // propagated with g_cs times longer sub-steps (opacity corrected for
    // them); the transmittance stays at full resolution with hard borders.
    const int g = inputs.scattering ? std::clamp(inputs.chromaSubsampling, 1, 4) : 1;
    auto addSweep = [&](const PropagationAxis& axis, glm::ivec3 dims, bool luminanceOnly,
                        bool scattering, float subStepMm) {
        Sweep s{axis,       dims,      luminanceOnly,
                scattering, subStepMm, static_cast<int>(b.mSweeps.size())};
        b.mSweeps.push_back(s);
        b.mTemporaryBytes += texelCount(dims) * (luminanceOnly ? 2 : 8);
        b.mSlicesTotal += dims[axis.axis];
        return s.texture;
    };
    const float subStep = 0.5f * referenceStepMm;
    if (g == 1) {
        for (const PropagationAxis& axis : b.mPropagations)
            b.mLuminance.push_back(addSweep(axis, dPropagation, false, inputs.scattering, subStep));
    } else {
        const float fine = inputs.supersampled ? 2.0f : 1.0f;
        const glm::ivec3 dChroma =
            illuminationDims(volumeDims, boxSize, inputs.resolution * fine / static_cast<float>(g),
                             inputs.isotropicCells);
        for (const PropagationAxis& axis : b.mPropagations)
            b.mChroma.push_back(addSweep(axis, dChroma, false, true, subStep * g));
        for (const PropagationAxis& axis : b.mPropagations)
            b.mLuminance.push_back(addSweep(axis, dPropagation, true, false, subStep));
    }
    b.mSlicesTotal += b.mDims.z;  // the blend's steps
    return build;
}

double IlluminationBuild::progress() const {
    return mSlicesTotal > 0 ? static_cast<double>(mSlicesDone) / mSlicesTotal : 1.0;
}

void IlluminationBuild::allocate() {
    for (const Sweep& s : mSweeps) {
        if (s.luminanceOnly) {
            mTextures.push_back(createLuminanceTexture(s.dims));
            continue;
        }
        mTextures.push_back(createIlluminationTexture(s.dims));
        // Subsampled chroma is upsampled by the blend: it repeats the edge,
        // not the white border.
        if (!mChroma.empty())
            for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
                glTextureParameteri(mTextures.back().id(), wrap, GL_CLAMP_TO_EDGE);
    }
}

Status IlluminationBuild::advance(ProgramCache& programs, const VolumeTexture& volume,
                                  const TransferFunctionTexture& tfReference,
                                  std::optional<Clock::time_point> deadline) {
    glFinish();
    const auto start = Clock::now();
    ++mCalls;
    if (!begun()) allocate();
    // Each step waited for against the deadline: on a CPU rasteriser one
    // slice of a fine grid alone takes tens of milliseconds.
    bool spent = false;
    auto outOfTime = [&] {
        if (deadline && !spent) {
            glFinish();
            spent = Clock::now() >= *deadline;
        }
        return spent;
    };
    Status st = propagateSteps(programs, volume, tfReference, outOfTime);
    if (st && propagated() && !spent) st = blendSteps(programs, deadline.has_value(), outOfTime);
    glFinish();
    mWorkMs += millisecondsSince(start);
    return st;
}

Status IlluminationBuild::propagateSteps(ProgramCache& programs, const VolumeTexture& volume,
                                         const TransferFunctionTexture& tfReference,
                                         const std::function<bool()>& outOfTime) {
    bool stop = false;
    while (!propagated() && !stop) {
        const Sweep& s = mSweeps[mNextSweep];
        auto program = propagateProgram(programs, volume, tfReference, mBoxSize, mReferenceStepMm,
                                        mInputs, s.luminanceOnly);
        if (!program) return program.error();
        const GlProgram& p = **program;
        p.set("uScattering", s.scattering ? 1 : 0);
        p.set("uSubStepMm", s.subStepMm);
        const GLenum format = s.luminanceOnly ? GL_R16F : GL_RGBA16F;
        const int slices = s.dims[s.axis.axis];
        while (mNextSlice < slices && !stop) {
            propagateSlices(p, s.axis, s.dims, mTextures[s.texture], format, mNextSlice,
                            mNextSlice + 1);
            ++mNextSlice;
            ++mSlicesDone;
            stop = outOfTime();
        }
        if (mNextSlice >= slices) {
            ++mNextSweep;
            mNextSlice = 0;
        }
    }
    glBindImageTexture(IMAGE_LIGHTVOL, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
    glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, 0);
    glUseProgram(0);
    return {};
}

Status IlluminationBuild::blendSteps(ProgramCache& programs, bool bounded,
                                     const std::function<bool()>& outOfTime) {
    if (mResult.id() == 0) mResult = createResultTexture(mDims, mInputs);
    // About 2^16 cells a step when bounded (a few milliseconds on llvmpipe).
    const int perStep = bounded ? std::max(1, 65536 / std::max(mDims.x * mDims.y, 1)) : mDims.z;
    while (mBlendNext < mDims.z) {
        const int end = std::min(mBlendNext + perStep, mDims.z);
        Status st = blendSlices(programs, mResult, mDims, mInputs, mBlendNext, end,
                                [this](const GlProgram& b) { bindBlend(b); });
        if (!st) return st;
        mSlicesDone += end - mBlendNext;
        mBlendNext = end;
        if (outOfTime()) break;
    }
    return {};
}

void IlluminationBuild::bindBlend(const GlProgram& b) const {
    const std::vector<int>& chroma = mChroma.empty() ? mLuminance : mChroma;
    const bool two = mLuminance.size() == 2;
    b.set("uFaces", two ? 2 : 1);
    b.set("uEyeCombine", 0);
    b.set("uLuminanceAveraged", mInputs.supersampled ? 1 : 0);
    b.set("uWeightPrincipal", mPropagations[0].weight);
    glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, mTextures[mLuminance[0]].id());
    glBindTextureUnit(BINDING_LIGHTVOL_CHROMA, mTextures[chroma[0]].id());
    glBindTextureUnit(BINDING_LIGHTVOL_SECOND, mTextures[mLuminance[two ? 1 : 0]].id());
    glBindTextureUnit(BINDING_LIGHTVOL_CHROMA_SECOND, mTextures[chroma[two ? 1 : 0]].id());
}

Result<std::shared_ptr<IlluminationVolume>> IlluminationBuild::finish(ProgramCache& programs) {
    if (!done() || mResult.id() == 0)
        return makeError("IlluminationBuild::finish(): the build is not done");
    glFinish();
    const auto start = Clock::now();
    if (Status st = completeResult(programs, mResult, mDims, mInputs, mBoxSize); !st)
        return st.error();
    auto result = std::make_shared<IlluminationVolume>();
    result->mDims = mDims;
    result->mInputsKey = mInputsKey;
    result->mPropagations = mPropagations;
    result->mBytes = resultBytes(mDims, mInputs);
    result->mApron = apronOf(mInputs);
    result->mBuildBytes = mTemporaryBytes;
    result->mTexture = std::move(mResult);
    mTextures.clear();
    glFinish();
    result->mBuildMs = mWorkMs + millisecondsSince(start);
    return result;
}

}  // namespace obscura
