#pragma once
// The shared front-to-back ray-casting pass of the baseline methods:
// camera rays, clip box and plane, jitter, empty-space skipping, early
// termination, optional Blinn-Phong. Other methods reuse it for primary rays.
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/RenderMethod.h"

namespace obscura {

struct PhongParameters {
    float ambient = 0.25f;
    float diffuse = 0.75f;
    float specular = 0.35f;
    float shininess = 32.0f;
    float fadeLow = 0.004f;
    float fadeHigh = 0.04f;
    // Jittered passes averaged into the frame (docs/methods/baselines.md,
    // "Jittered passes"): pass k starts its rays at fract(jitter + k/passes)
    // of a step, so the passes stratify the step and the per-pixel jitter
    // noise falls by about sqrt(passes). 1: one pass, as before.
    int passes = 1;
};

// The phong parameters (ambient, diffuse, specular, shininess, fadeLow,
// fadeHigh, and passes where the schema has it) of a method's values, for
// methods that reuse phong's schema.
PhongParameters phongParametersFrom(const ParameterValues& values);

enum class RaycastShading { None, Phong };

// The most samples one primary ray of the scene takes (uMaxSamples):
// raySampleBound of the volume's diagonal at the scene's step.
std::int64_t maxRaySamples(const RenderContext& context);

// Sets the camera/clip/step uniforms shared by every ray-casting shader,
// uMaxSamples included.
void setRayUniforms(const GlProgram& program, const RenderContext& context,
                    const FrameTarget& target);

// For the passes that draw raycast.frag: a frame drawn with interleaved
// jitter says so in its stats (interleavedJitter = 1), so that whoever
// receives it resolves the 2x2 pattern (obscura/render/InterleavedResolve.h).
void noteInterleavedJitter(RenderContext& context);

// For the passes whose jittered starts follow RenderSettings::passStart():
// the frame says so in its stats (stillRefinable = 1), so that the server
// may refine a still over several frames (docs/methods/baselines.md,
// "Refined stills").
void noteStillRefinable(RenderContext& context);

// The Blinn-Phong uniforms of common_shading.glsl (light, material, fade).
void setPhongUniforms(const GlProgram& program, const Scene& scene, const PhongParameters& phong);

// The structures drawRaycast() builds for a shading mode, for methods'
// structures() declarations.
std::vector<StructureDeclaration> raycastStructures(RaycastShading shading);

// What a method adds to the shared ray cast (the first-hit hooks of dsat3d
// and vom in raycast.frag): extra defines, and a callback that sets its
// uniforms, textures and images after the pass has bound its own.
struct RaycastExtension {
    std::vector<ShaderDefine> defines;
    std::function<void(const GlProgram&)> bind;
    // The rows to draw, where not the scene's (Scene::rows): a pass that
    // filters its output across rows (vao's blur) draws a band's apron too.
    std::optional<RowBand> rows;
};

Status drawRaycast(RenderContext& context, FrameTarget& target, RaycastShading shading,
                   const PhongParameters& phong = {}, const RaycastExtension* extension = nullptr);

}  // namespace obscura
