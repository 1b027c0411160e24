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

namespace obscura {
namespace {

constexpr GLuint SLICE_GROUP = 8;      // local_size_x/y of lightvol_propagate.comp
constexpr GLuint BLEND_GROUP = 4;      // local_size of lightvol_blend.comp
constexpr GLuint PREFILTER_GROUP = 8;  // local_size_x/y of bspline_prefilter.comp

GlTexture createIlluminationTexture(glm::ivec3 dims, GLenum format = GL_RGBA16F) {
    GlTexture texture = createTexture(GL_TEXTURE_3D);
    const GLuint id = texture.id();
    glTextureStorage3D(id, 1, format, dims.x, dims.y, dims.z);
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

std::size_t texelCount(glm::ivec3 d) {
    return static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
           static_cast<std::size_t>(d.z);
}

GLuint groups(int n, GLuint size) {
    return (static_cast<GLuint>(n) + size - 1) / size;
}

// One sweep of lightvol_propagate.comp along `axis` into `target` (RGBA16F,
// or R16F for the transmittance-only program, `dims`): slice i reads slice i-1 through the sampler
// and writes slice i through the image; the barrier orders the dispatches.
void propagate(const GlProgram& p, const PropagationAxis& axis, glm::ivec3 dims,
               const GlTexture& target, GLenum format = GL_RGBA16F) {
    glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, target.id());
    glBindImageTexture(IMAGE_LIGHTVOL, target.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    const int axisU = (axis.axis + 1) % 3;
    const int axisV = (axis.axis + 2) % 3;
    p.set("uDims", dims);
    p.set("uAxis", axis.axis);
    p.set("uAxisU", axisU);
    p.set("uAxisV", axisV);
    p.set("uSign", axis.sign);
    p.set("uLightPosition", axis.lightPosition);
    const int slices = dims[axis.axis];
    for (int s = 0; s < slices; ++s) {
        p.set("uSliceIndex", axis.sign > 0 ? s : slices - 1 - s);
        p.set("uFirst", s == 0 ? 1 : 0);
        glDispatchCompute(groups(dims[axisU], SLICE_GROUP), groups(dims[axisV], SLICE_GROUP), 1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
}

// An R16F transmittance texture that samples as (1, 1, 1, T), the layout
// of the RGBA propagations, for the propagation itself and the blend.
GlTexture createLuminanceTexture(glm::ivec3 dims) {
    GlTexture texture = createIlluminationTexture(dims, GL_R16F);
    const GLint swizzle[4] = {GL_ONE, GL_ONE, GL_ONE, GL_RED};
    glTextureParameteriv(texture.id(), GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    return texture;
}

// The propagate program with the uniforms every pass shares.
Result<const GlProgram*> propagateProgram(ProgramCache& programs, const VolumeTexture& volume,
                                          const TransferFunctionTexture& tfReference,
                                          glm::vec3 boxSize, float referenceStepMm,
                                          const LightVolumeInputs& inputs,
                                          bool luminanceOnly = false) {
    std::vector<ShaderDefine> defines;
    if (luminanceOnly) defines.push_back({"LIGHTVOL_LUMINANCE_ONLY", "1"});
    auto program = programs.get({{GL_COMPUTE_SHADER, "lightvol_propagate.comp"}}, defines);
    if (!program) return program.error();
    const GlProgram& p = **program;
    p.use();
    p.set("uPointLight", inputs.pointLight ? 1 : 0);
    p.set("uTravel", glm::normalize(inputs.travel));
    p.set("uBoxSize", boxSize);
    p.set("uRefStep", referenceStepMm);
    p.set("uValueScale", volume.valueScale());
    p.set("uValueBias", volume.valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uConeAngle", std::clamp(inputs.coneAngle, 0.0f, std::numbers::pi_v<float> / 4.0f));
    p.set("uConeExponent", inputs.coneExponent);
    p.set("uEyePass", 0);
    p.set("uClipMin", inputs.clipMin);
    p.set("uClipMax", inputs.clipMax);
    p.set("uClipPlane", inputs.clipPlane);
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    glBindTextureUnit(BINDING_LIGHTVOL_TF, tfReference.texture().id());
    return program;
}

// bspline_prefilter.comp along each axis of `texture` (RGBA16F, in place,
// `dims` + 2 texels per axis): the samples at texels 1 ... dims become the
// coefficients of their interpolating cubic B-spline at 0 ... dims + 1. Each
// axis filters the lines through the aprons of the axes filtered before it.
// Beyond the faces in `white` the signal is 1 (the light entering), beyond
// the others it continues the last sample (the lookups stop there).
Status prefilterBspline(ProgramCache& programs, const GlTexture& texture, glm::ivec3 dims,
                        const EntryFaces& white) {
    auto program = programs.get({{GL_COMPUTE_SHADER, "bspline_prefilter.comp"}}, {});
    if (!program) return program.error();
    const GlProgram& p = **program;
    p.use();
    p.set("uDims", dims);
    glBindImageTexture(IMAGE_LIGHTVOL, texture.id(), 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA16F);
    for (int axis = 0; axis < 3; ++axis) {
        const int axisU = (axis + 1) % 3;
        const int axisV = (axis + 2) % 3;
        auto range = [&](int other) {  // [min, max) in texels
            const bool filtered = other < axis;
            return glm::ivec2(filtered ? 0 : 1, dims[other] + (filtered ? 2 : 1));
        };
        const glm::ivec2 u = range(axisU);
        const glm::ivec2 v = range(axisV);
        p.set("uAxis", axis);
        p.set("uAxisU", axisU);
        p.set("uAxisV", axisV);
        p.set("uLineMin", glm::ivec2(u.x, v.x));
        p.set("uLineMax", glm::ivec2(u.y, v.y));
        p.set("uWhiteBeyond", glm::ivec2(white.low[axis] ? 1 : 0, white.high[axis] ? 1 : 0));
        glDispatchCompute(groups(u.y - u.x, PREFILTER_GROUP), groups(v.y - v.x, PREFILTER_GROUP),
                          1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
    return {};
}

// The result's texel format: RGBA8 (compact) or RGBA16F; coefficients,
// which leave [0, 1] near edges, always RGBA16F.
GLenum resultFormat(const LightVolumeInputs& inputs) {
    return inputs.compact && !inputs.interpolatingCoefficients ? GL_RGBA8 : GL_RGBA16F;
}

// The coefficients' texture has an apron of one cell on every side.
int apronOf(const LightVolumeInputs& inputs) {
    return inputs.interpolatingCoefficients ? 1 : 0;
}

std::size_t resultBytes(glm::ivec3 dims, const LightVolumeInputs& inputs) {
    return texelCount(dims + 2 * apronOf(inputs)) * (resultFormat(inputs) == GL_RGBA8 ? 4 : 8);
}

// lightvol_blend.comp into a new texture of `dims` in the result format,
// then, for an interpolating lookup, the B-spline prefilter over it.
Result<GlTexture> finish(ProgramCache& programs, glm::ivec3 dims, const LightVolumeInputs& inputs,
                         glm::vec3 boxSize, const std::function<void(const GlProgram&)>& bind) {
    const GLenum format = resultFormat(inputs);
    std::vector<ShaderDefine> defines;
    if (format == GL_RGBA8) defines.push_back({"LIGHTVOL_OUT_RGBA8", "1"});
    auto program = programs.get({{GL_COMPUTE_SHADER, "lightvol_blend.comp"}}, defines);
    if (!program) return program.error();
    const int apron = apronOf(inputs);
    GlTexture result = createIlluminationTexture(dims + 2 * apron, format);
    if (apron > 0) {
        // The aprons start as the white outside (the prefilter's boundary).
        const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
        glClearTexImage(result.id(), 0, GL_RGBA, GL_FLOAT, white);
    }
    const GlProgram& b = **program;
    b.use();
    b.set("uDims", dims);
    b.set("uOutOffset", glm::ivec3(apron));
    bind(b);
    glBindImageTexture(IMAGE_LIGHTVOL, result.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glDispatchCompute(groups(dims.x, BLEND_GROUP), groups(dims.y, BLEND_GROUP),
                      groups(dims.z, BLEND_GROUP));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    for (GLuint unit : {BINDING_LIGHTVOL_PREVIOUS, BINDING_LIGHTVOL_SECOND, BINDING_LIGHTVOL_CHROMA,
                        BINDING_LIGHTVOL_CHROMA_SECOND, BINDING_LIGHTVOL})
        glBindTextureUnit(unit, 0);
    if (inputs.interpolatingCoefficients) {
        Status filtered =
            prefilterBspline(programs, result, dims, lightEntryFaces(inputs, boxSize));
        if (!filtered) return filtered.error();
    }
    glBindImageTexture(IMAGE_LIGHTVOL, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA16F);
    glUseProgram(0);
    return result;
}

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
    glFinish();
    const auto start = std::chrono::steady_clock::now();
    auto program =
        propagateProgram(programs, volume, tfReference, boxSize, referenceStepMm, inputs);
    if (!program) return program.error();
    const GlProgram& p = **program;

    auto result = std::make_shared<IlluminationVolume>();
    const glm::ivec3 d =
        illuminationDims(volume.dims(), boxSize, inputs.resolution, inputs.isotropicCells);
    // Supersampled: propagated on a grid twice as fine per axis, each cell
    // then the mean of its 2^3 fine cells (one trilinear fetch at its centre
    // in the blend): a cell average, not a point sample, of the light.
    const int fine = inputs.supersampled ? 2 : 1;
    const glm::ivec3 dPropagation = d * fine;
    // Chroma subsampling (paper 4.1): the chromaticity at resolution / g_cs,
    // propagated with g_cs times longer sub-steps (opacity corrected for
    // them); the transmittance stays at full resolution with hard borders.
    const int g = inputs.scattering ? std::clamp(inputs.chromaSubsampling, 1, 4) : 1;
    const glm::ivec3 dChroma =
        g > 1
            ? illuminationDims(volume.dims(), boxSize,
                               inputs.resolution * static_cast<float>(fine) / static_cast<float>(g),
                               inputs.isotropicCells)
            : dPropagation;
    const glm::dvec3 cells(dPropagation);
    if (cells.x * cells.y * cells.z > MAX_PROPAGATION_CELLS)
        return makeError("lightvol: a propagation grid of " + std::to_string(dPropagation.x) + "x" +
                         std::to_string(dPropagation.y) + "x" + std::to_string(dPropagation.z) +
                         " cells exceeds 2^27; lower resolution or turn supersampled off");
    result->mDims = d;
    result->mInputsKey = inputsKey;
    result->mPropagations = choosePropagationAxes(inputs, boxSize);
    result->mBytes = resultBytes(d, inputs);
    result->mApron = apronOf(inputs);

    std::vector<GlTexture> luminance;
    std::vector<GlTexture> chroma;
    if (g == 1) {
        p.set("uScattering", inputs.scattering ? 1 : 0);
        p.set("uSubStepMm", 0.5f * referenceStepMm);
        for (const PropagationAxis& axis : result->mPropagations) {
            luminance.push_back(createIlluminationTexture(dPropagation));
            propagate(p, axis, dPropagation, luminance.back());
            result->mBuildBytes += texelCount(dPropagation) * 8;
        }
    } else {
        p.set("uScattering", 1);
        p.set("uSubStepMm", 0.5f * referenceStepMm * static_cast<float>(g));
        for (const PropagationAxis& axis : result->mPropagations) {
            chroma.push_back(createIlluminationTexture(dChroma));
            propagate(p, axis, dChroma, chroma.back());
            // Upsampled by the blend pass: repeat the edge, not the white border.
            for (GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
                glTextureParameteri(chroma.back().id(), wrap, GL_CLAMP_TO_EDGE);
            result->mBuildBytes += texelCount(dChroma) * 8;
        }
        auto luminanceProgram =
            propagateProgram(programs, volume, tfReference, boxSize, referenceStepMm, inputs, true);
        if (!luminanceProgram) return luminanceProgram.error();
        const GlProgram& l = **luminanceProgram;
        l.set("uScattering", 0);
        l.set("uSubStepMm", 0.5f * referenceStepMm);
        for (const PropagationAxis& axis : result->mPropagations) {
            luminance.push_back(createLuminanceTexture(dPropagation));
            propagate(l, axis, dPropagation, luminance.back(), GL_R16F);
            result->mBuildBytes += texelCount(dPropagation) * 2;
        }
    }
    const std::vector<GlTexture>& chromaSource = g > 1 ? chroma : luminance;
    auto finished = finish(programs, d, inputs, boxSize, [&](const GlProgram& b) {
        const bool two = luminance.size() == 2;
        b.set("uFaces", two ? 2 : 1);
        b.set("uEyeCombine", 0);
        b.set("uLuminanceAveraged", fine > 1 ? 1 : 0);
        b.set("uWeightPrincipal", result->mPropagations[0].weight);
        glBindTextureUnit(BINDING_LIGHTVOL_PREVIOUS, luminance[0].id());
        glBindTextureUnit(BINDING_LIGHTVOL_CHROMA, chromaSource[0].id());
        glBindTextureUnit(BINDING_LIGHTVOL_SECOND, luminance[two ? 1 : 0].id());
        glBindTextureUnit(BINDING_LIGHTVOL_CHROMA_SECOND, chromaSource[two ? 1 : 0].id());
    });
    if (!finished) return finished.error();
    result->mTexture = std::move(*finished);
    luminance.clear();
    chroma.clear();
    glFinish();
    result->mBuildMs = millisecondsSince(start);
    return result;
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
    propagate(p, result->mPropagations[0], d, outgoing);
    auto finished = finish(programs, d, inputs, boxSize, [&](const GlProgram& b) {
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
