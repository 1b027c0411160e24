#pragma once
// The GL passes lightvol's builds share (IlluminationBuild, the eye pass of
// IlluminationVolume): textures of the illumination grid, the propagation's
// slices, the blend of the propagations into the result, the B-spline
// prefilter. docs/methods/lightvol.md.
#include <cstddef>
#include <functional>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/gpu/GlProgram.h"
#include "obscura/render/StructureCache.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/lighting/IlluminationVolume.h"

namespace obscura {

class ProgramCache;

namespace light_propagation {

// A 3D texture of `dims`, linear, with a white border: outside the grid the
// light is unattenuated.
GlTexture createIlluminationTexture(glm::ivec3 dims, GLenum format = GL_RGBA16F);

// An R16F transmittance texture that samples as (1, 1, 1, T), the layout of
// the RGBA propagations.
GlTexture createLuminanceTexture(glm::ivec3 dims);

std::size_t texelCount(glm::ivec3 d);

// lightvol_propagate.comp with the uniforms every propagation shares, bound
// and in use.
Result<const GlProgram*> propagateProgram(ProgramCache& programs, const VolumeTexture& volume,
                                          const TransferFunctionTexture& tfReference,
                                          glm::vec3 boxSize, float referenceStepMm,
                                          const LightVolumeInputs& inputs,
                                          bool luminanceOnly = false);

// Slices [first, end) of one sweep of `p` along `axis` into `target` (of
// `dims`, `format`), in the sweep's order (slice 0 is the one nearest the
// light): slice i reads slice i-1 through the sampler and writes slice i
// through the image; a barrier orders the dispatches.
void propagateSlices(const GlProgram& p, const PropagationAxis& axis, glm::ivec3 dims,
                     const GlTexture& target, GLenum format, int first, int end);

// The result's texel format, its apron (cells around the grid) and bytes.
GLenum resultFormat(const LightVolumeInputs& inputs);
int apronOf(const LightVolumeInputs& inputs);
std::size_t resultBytes(glm::ivec3 dims, const LightVolumeInputs& inputs);

// The result's texture: `dims` plus the apron, in the result format; the
// apron starts as the white outside (the prefilter's boundary).
GlTexture createResultTexture(glm::ivec3 dims, const LightVolumeInputs& inputs);

// lightvol_blend.comp over the grid's slices z in [first, end) into
// `result` (`bind` sets the blend's sources and uniforms).
Status blendSlices(ProgramCache& programs, const GlTexture& result, glm::ivec3 dims,
                   const LightVolumeInputs& inputs, int first, int end,
                   const std::function<void(const GlProgram&)>& bind);

// After the blend: for an interpolating lookup the B-spline prefilter over
// `result`; then the image and program are unbound.
Status completeResult(ProgramCache& programs, const GlTexture& result, glm::ivec3 dims,
                      const LightVolumeInputs& inputs, glm::vec3 boxSize);

// createResultTexture, blendSlices over every slice, completeResult.
Result<GlTexture> blendResult(ProgramCache& programs, glm::ivec3 dims,
                              const LightVolumeInputs& inputs, glm::vec3 boxSize,
                              const std::function<void(const GlProgram&)>& bind);

}  // namespace light_propagation
}  // namespace obscura
