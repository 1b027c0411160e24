#include "render/lighting/LightPropagation.h"

#include <algorithm>
#include <numbers>
#include <vector>

#include "obscura/render/RenderContext.h"
#include "render/ShaderBindings.h"

namespace obscura::light_propagation {
namespace {

constexpr GLuint SLICE_GROUP = 8;      // local_size_x/y of lightvol_propagate.comp
constexpr GLuint BLEND_GROUP = 4;      // local_size of lightvol_blend.comp
constexpr GLuint PREFILTER_GROUP = 8;  // local_size_x/y of bspline_prefilter.comp

GLuint groups(int n, GLuint size) {
    return (static_cast<GLuint>(n) + size - 1) / size;
}

}  // namespace

GlTexture createIlluminationTexture(glm::ivec3 dims, GLenum format) {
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

void propagateSlices(const GlProgram& p, const PropagationAxis& axis, glm::ivec3 dims,
                     const GlTexture& target, GLenum format, int first, int end) {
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
    for (int s = std::max(first, 0); s < std::min(end, slices); ++s) {
        p.set("uSliceIndex", axis.sign > 0 ? s : slices - 1 - s);
        p.set("uFirst", s == 0 ? 1 : 0);
        glDispatchCompute(groups(dims[axisU], SLICE_GROUP), groups(dims[axisV], SLICE_GROUP), 1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    }
}

GlTexture createLuminanceTexture(glm::ivec3 dims) {
    GlTexture texture = createIlluminationTexture(dims, GL_R16F);
    const GLint swizzle[4] = {GL_ONE, GL_ONE, GL_ONE, GL_RED};
    glTextureParameteriv(texture.id(), GL_TEXTURE_SWIZZLE_RGBA, swizzle);
    return texture;
}

Result<const GlProgram*> propagateProgram(ProgramCache& programs, const VolumeTexture& volume,
                                          const TransferFunctionTexture& tfReference,
                                          glm::vec3 boxSize, float referenceStepMm,
                                          const LightVolumeInputs& inputs, bool luminanceOnly) {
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

namespace {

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

}  // namespace

GlTexture createResultTexture(glm::ivec3 dims, const LightVolumeInputs& inputs) {
    const int apron = apronOf(inputs);
    GlTexture result = createIlluminationTexture(dims + 2 * apron, resultFormat(inputs));
    if (apron > 0) {
        const float white[4] = {1.0f, 1.0f, 1.0f, 1.0f};
        glClearTexImage(result.id(), 0, GL_RGBA, GL_FLOAT, white);
    }
    return result;
}

Status blendSlices(ProgramCache& programs, const GlTexture& result, glm::ivec3 dims,
                   const LightVolumeInputs& inputs, int first, int end,
                   const std::function<void(const GlProgram&)>& bind) {
    const GLenum format = resultFormat(inputs);
    std::vector<ShaderDefine> defines;
    if (format == GL_RGBA8) defines.push_back({"LIGHTVOL_OUT_RGBA8", "1"});
    auto program = programs.get({{GL_COMPUTE_SHADER, "lightvol_blend.comp"}}, defines);
    if (!program) return program.error();
    first = std::max(first, 0);
    end = std::min(end, dims.z);
    if (first >= end) return {};
    const GlProgram& b = **program;
    b.use();
    b.set("uDims", dims);
    b.set("uOutOffset", glm::ivec3(apronOf(inputs)));
    b.set("uFirstSlice", first);
    bind(b);
    glBindImageTexture(IMAGE_LIGHTVOL, result.id(), 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glDispatchCompute(groups(dims.x, BLEND_GROUP), groups(dims.y, BLEND_GROUP),
                      groups(end - first, BLEND_GROUP));
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    for (GLuint unit : {BINDING_LIGHTVOL_PREVIOUS, BINDING_LIGHTVOL_SECOND, BINDING_LIGHTVOL_CHROMA,
                        BINDING_LIGHTVOL_CHROMA_SECOND, BINDING_LIGHTVOL})
        glBindTextureUnit(unit, 0);
    glBindImageTexture(IMAGE_LIGHTVOL, 0, 0, GL_TRUE, 0, GL_WRITE_ONLY, format);
    glUseProgram(0);
    return {};
}

Status completeResult(ProgramCache& programs, const GlTexture& result, glm::ivec3 dims,
                      const LightVolumeInputs& inputs, glm::vec3 boxSize) {
    if (inputs.interpolatingCoefficients) {
        Status filtered =
            prefilterBspline(programs, result, dims, lightEntryFaces(inputs, boxSize));
        if (!filtered) return filtered;
    }
    glBindImageTexture(IMAGE_LIGHTVOL, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_RGBA16F);
    glUseProgram(0);
    return {};
}

Result<GlTexture> blendResult(ProgramCache& programs, glm::ivec3 dims,
                              const LightVolumeInputs& inputs, glm::vec3 boxSize,
                              const std::function<void(const GlProgram&)>& bind) {
    GlTexture result = createResultTexture(dims, inputs);
    if (Status st = blendSlices(programs, result, dims, inputs, 0, dims.z, bind); !st)
        return st.error();
    if (Status st = completeResult(programs, result, dims, inputs, boxSize); !st) return st.error();
    return result;
}

}  // namespace obscura::light_propagation
