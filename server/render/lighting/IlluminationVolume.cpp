#include "render/lighting/IlluminationVolume.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <numbers>

#include "obscura/gpu/GlProgram.h"
#include "obscura/render/RenderContext.h"
#include "render/ShaderBindings.h"

namespace obscura {
namespace {

constexpr GLuint SLICE_GROUP = 8;  // local_size_x/y of lightvol_propagate.comp
constexpr GLuint BLEND_GROUP = 4;  // local_size of lightvol_blend.comp

GlTexture createIlluminationTexture(glm::ivec3 dims) {
    GlTexture texture = createTexture(GL_TEXTURE_3D);
    const GLuint id = texture.id();
    glTextureStorage3D(id, 1, GL_RGBA16F, dims.x, dims.y, dims.z);
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    // Outside the grid the light is white and unattenuated (nothing outside
    // the volume absorbs): lookups at the volume's faces blend towards it
    // instead of repeating the first cell, which inside an opaque medium has
    // T = 0 already half a cell below the face.
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_BORDER);
    glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_BORDER);
    glTextureParameteri(id, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_BORDER);
    const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
    glTextureParameterfv(id, GL_TEXTURE_BORDER_COLOR, white);
    return texture;
}

GLuint groups(int n, GLuint size) {
    return (static_cast<GLuint>(n) + size - 1) / size;
}

}  // namespace

glm::ivec3 illuminationDims(glm::ivec3 volumeDims, float resolution) {
    const glm::vec3 scaled = glm::round(glm::vec3(volumeDims) * resolution);
    return glm::max(glm::ivec3(scaled), glm::ivec3(2));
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
    auto propagate = programs.get({{GL_COMPUTE_SHADER, "lightvol_propagate.comp"}});
    if (!propagate) return propagate.error();
    auto blend = programs.get({{GL_COMPUTE_SHADER, "lightvol_blend.comp"}});
    if (!blend) return blend.error();

    glFinish();
    const auto start = std::chrono::steady_clock::now();
    auto result = std::make_shared<IlluminationVolume>();
    const glm::ivec3 d = illuminationDims(volume.dims(), inputs.resolution);
    result->mDims = d;
    result->mInputsKey = inputsKey;
    result->mPropagations = choosePropagationAxes(inputs, boxSize);
    result->mBytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                     static_cast<std::size_t>(d.z) * 8;

    const GlProgram& p = **propagate;
    p.use();
    p.set("uDims", d);
    p.set("uPointLight", inputs.pointLight ? 1 : 0);
    p.set("uTravel", glm::normalize(inputs.travel));
    p.set("uBoxSize", boxSize);
    p.set("uRefStep", referenceStepMm);
    p.set("uValueScale", volume.valueScale());
    p.set("uValueBias", volume.valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uConeAngle", std::clamp(inputs.coneAngle, 0.0f, std::numbers::pi_v<float> / 4.0f));
    p.set("uConeExponent", inputs.coneExponent);
    p.set("uScattering", inputs.scattering ? 1 : 0);
    p.set("uClipMin", inputs.clipMin);
    p.set("uClipMax", inputs.clipMax);
    p.set("uClipPlane", inputs.clipPlane);
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    glBindTextureUnit(BINDING_LIGHTVOL_TF, tfReference.texture().id());

    std::vector<GlTexture> propagated;
    for (const PropagationAxis& axis : result->mPropagations) {
        propagated.push_back(createIlluminationTexture(d));
        const GLuint id = propagated.back().id();
        // Slice i reads slice i-1 through the sampler and writes slice i
        // through the image; the barrier orders the dispatches.
        glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, id);
        glBindImageTexture(IMAGE_LIGHTVOL, id, 0, GL_TRUE, 0, GL_WRITE_ONLY, GL_RGBA16F);
        const int axisU = (axis.axis + 1) % 3;
        const int axisV = (axis.axis + 2) % 3;
        p.set("uAxis", axis.axis);
        p.set("uAxisU", axisU);
        p.set("uAxisV", axisV);
        p.set("uSign", axis.sign);
        p.set("uLightPosition", axis.lightPosition);
        const int slices = d[axis.axis];
        for (int s = 0; s < slices; ++s) {
            p.set("uSliceIndex", axis.sign > 0 ? s : slices - 1 - s);
            p.set("uFirst", s == 0 ? 1 : 0);
            glDispatchCompute(groups(d[axisU], SLICE_GROUP), groups(d[axisV], SLICE_GROUP), 1);
            glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        }
    }

    if (propagated.size() == 2) {
        const GlProgram& b = **blend;
        b.use();
        b.set("uDims", d);
        b.set("uWeightPrincipal", result->mPropagations[0].weight);
        glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, propagated[0].id());
        glBindImageTexture(IMAGE_LIGHTVOL, propagated[1].id(), 0, GL_TRUE, 0, GL_READ_WRITE,
                           GL_RGBA16F);
        glDispatchCompute(groups(d.x, BLEND_GROUP), groups(d.y, BLEND_GROUP),
                          groups(d.z, BLEND_GROUP));
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        result->mTexture = std::move(propagated[1]);
    } else {
        result->mTexture = std::move(propagated[0]);
    }
    glBindImageTexture(IMAGE_LIGHTVOL, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA16F);
    glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, 0);
    glUseProgram(0);
    propagated.clear();
    glFinish();
    result->mBuildMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return result;
}

std::vector<glm::vec4> IlluminationVolume::readBack() const {
    std::vector<glm::vec4> texels(static_cast<std::size_t>(mDims.x) * mDims.y * mDims.z);
    glGetTextureImage(mTexture.id(), 0, GL_RGBA, GL_FLOAT,
                      static_cast<GLsizei>(texels.size() * sizeof(glm::vec4)), texels.data());
    return texels;
}

}  // namespace obscura
