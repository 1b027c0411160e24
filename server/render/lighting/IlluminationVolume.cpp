#include "render/lighting/IlluminationVolume.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>

#include "obscura/gpu/GlProgram.h"
#include "obscura/render/RenderContext.h"
#include "render/ShaderBindings.h"
#include "render/lighting/IlluminationBuild.h"
#include "render/lighting/LightPropagation.h"

namespace obscura {

using namespace light_propagation;

namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
        .count();
}

}  // namespace

glm::ivec3 illuminationDims(glm::ivec3 volumeDims, glm::vec3 boxSize, float resolution,
                            bool isotropic) {
    const glm::vec3 perVoxel = glm::max(glm::round(glm::vec3(volumeDims) * resolution), 2.0f);
    if (!isotropic) return glm::ivec3(perVoxel);
    const glm::vec3 spacing = boxSize / glm::vec3(glm::max(volumeDims, glm::ivec3(1)));
    float cellMm = std::min({spacing.x, spacing.y, spacing.z}) / resolution;
    if (!(cellMm > 0.0f) || !std::isfinite(cellMm)) return glm::ivec3(perVoxel);
    // Memory bound: at most 4x the cells of the per-voxel rule (anisotropy
    // beyond 4:1 coarsens every axis alike).
    const double limit = 4.0 * double(perVoxel.x) * double(perVoxel.y) * double(perVoxel.z);
    const glm::dvec3 cells = glm::dvec3(boxSize) / double(cellMm);
    const double total = cells.x * cells.y * cells.z;
    if (total > limit) cellMm *= static_cast<float>(std::cbrt(total / limit));
    return glm::ivec3(glm::max(glm::round(boxSize / cellMm), 2.0f));
}

EntryFaces lightEntryFaces(const LightVolumeInputs& inputs, glm::vec3 boxSize) {
    EntryFaces faces;
    for (int k = 0; k < 3; ++k) {
        const float half = 0.5f * boxSize[k];
        faces.low[k] = inputs.pointLight ? inputs.position[k] < -half : inputs.travel[k] > 1e-4f;
        faces.high[k] = inputs.pointLight ? inputs.position[k] > half : inputs.travel[k] < -1e-4f;
    }
    return faces;
}

std::vector<PropagationAxis> choosePropagationAxes(const LightVolumeInputs& inputs,
                                                   glm::vec3 boxSize) {
    // The light vector as seen by the volume: the travel direction, or from a
    // point light to the box centre.
    glm::vec3 d = inputs.pointLight ? -inputs.position : inputs.travel;
    if (glm::dot(d, d) < 1e-12f) d = glm::vec3(0.0f, 0.0f, -1.0f);
    d = glm::normalize(d);
    // Projected area of the face normal to each axis.
    const glm::vec3 area{boxSize.y * boxSize.z, boxSize.x * boxSize.z, boxSize.x * boxSize.y};
    const glm::vec3 score = glm::abs(d) * area;
    std::array<int, 3> order{0, 1, 2};
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return score[a] > score[b]; });

    auto make = [&](int axis) {
        PropagationAxis p;
        p.axis = axis;
        p.sign = d[axis] >= 0.0f ? 1 : -1;
        p.lightPosition = inputs.position;
        // A point light between the planes of this axis (inside the volume or
        // beside it) is projected onto the entry face F0 (paper section 4.1).
        const float half = 0.5f * boxSize[axis];
        if (inputs.pointLight && p.lightPosition[axis] * static_cast<float>(-p.sign) < half)
            p.lightPosition[axis] = static_cast<float>(-p.sign) * half;
        return p;
    };
    auto weight = [&](int axis) {
        const float angle = std::acos(std::min(std::abs(d[axis]), 1.0f));
        return std::max(0.0f, 1.0f - 2.0f * angle / std::numbers::pi_v<float>);
    };

    std::vector<PropagationAxis> result{make(order[0])};
    const float w0 = weight(order[0]);
    const float w1 = weight(order[1]);
    if (inputs.blendFaces && w1 > 1e-3f && w0 + w1 > 0.0f) {
        result[0].weight = w0 / (w0 + w1);
        PropagationAxis second = make(order[1]);
        second.weight = w1 / (w0 + w1);
        result.push_back(second);
    }
    return result;
}

Result<std::shared_ptr<IlluminationVolume>> IlluminationVolume::build(
    ProgramCache& programs, const VolumeTexture& volume, const TransferFunctionTexture& tfReference,
    glm::vec3 boxSize, float referenceStepMm, const LightVolumeInputs& inputs,
    std::uint64_t inputsKey) {
    auto build =
        IlluminationBuild::plan(volume.dims(), boxSize, referenceStepMm, inputs, inputsKey);
    if (!build) return build.error();
    if (Status st = (*build)->advance(programs, volume, tfReference); !st) return st.error();
    return (*build)->finish(programs);
}

Result<std::shared_ptr<IlluminationVolume>> IlluminationVolume::buildEyeScattering(
    ProgramCache& programs, const VolumeTexture& volume, const TransferFunctionTexture& tfReference,
    glm::vec3 boxSize, float referenceStepMm, const IlluminationVolume& incoming,
    const LightVolumeInputs& inputs, glm::vec3 towardsEye, std::uint64_t inputsKey) {
    glFinish();
    const auto start = std::chrono::steady_clock::now();
    // Propagated like a directional light travelling to the eye, along the
    // face largest as seen from the camera, from back to front.
    LightVolumeInputs eye = inputs;
    eye.pointLight = false;
    eye.travel = glm::normalize(towardsEye);
    eye.blendFaces = false;
    auto program = propagateProgram(programs, volume, tfReference, boxSize, referenceStepMm, eye);
    if (!program) return program.error();
    const GlProgram& p = **program;

    auto result = std::make_shared<IlluminationVolume>();
    const glm::ivec3 d = incoming.dims();
    result->mDims = d;
    result->mInputsKey = inputsKey;
    result->mPropagations = choosePropagationAxes(eye, boxSize);
    result->mBytes = resultBytes(d, inputs);
    result->mApron = apronOf(inputs);
    result->mBuildBytes = texelCount(d) * 8;

    GlTexture outgoing = createIlluminationTexture(d);
    p.set("uEyePass", 1);
    p.set("uScattering", 1);
    p.set("uSubStepMm", 0.5f * referenceStepMm);
    glBindTextureUnit(BINDING_LIGHTVOL, incoming.texture().id());
    const PropagationAxis& axis = result->mPropagations[0];
    propagateSlices(p, axis, d, outgoing, GL_RGBA16F, 0, d[axis.axis]);
    auto finished = blendResult(programs, d, inputs, boxSize, [&](const GlProgram& b) {
        b.set("uFaces", 1);
        b.set("uEyeCombine", 1);
        b.set("uLuminanceAveraged", 0);
        b.set("uWeightPrincipal", 1.0f);
        glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, incoming.texture().id());
        glBindTextureUnit(BINDING_LIGHTVOL_SECOND, outgoing.id());
        glBindTextureUnit(BINDING_LIGHTVOL_CHROMA, incoming.texture().id());
        glBindTextureUnit(BINDING_LIGHTVOL_CHROMA_SECOND, outgoing.id());
    });
    if (!finished) return finished.error();
    result->mTexture = std::move(*finished);
    glFinish();
    result->mBuildMs = millisecondsSince(start);
    return result;
}

std::vector<glm::vec4> IlluminationVolume::readBack() const {
    std::vector<glm::vec4> texels(texelCount(textureDims()));
    glGetTextureImage(mTexture.id(), 0, GL_RGBA, GL_FLOAT,
                      static_cast<GLsizei>(texels.size() * sizeof(glm::vec4)), texels.data());
    return texels;
}

}  // namespace obscura
