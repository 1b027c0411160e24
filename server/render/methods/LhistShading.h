#pragma once
// The shading `lhist` and `reference-bleed` share (shaders/lhist_shade.glsl,
// docs/methods/lhist.md): one parameter list and one set of defines and
// uniforms, so that reference-bleed differs from lhist only in where the
// environment terms E_env/O_env come from.
#include <vector>

#include <glm/glm.hpp>

#include "obscura/render/MethodParameters.h"
#include "render/RaycastPass.h"

namespace obscura {

enum class LhistMode { Dvr = 0, Isosurface = 1 };
enum class LhistInterpolation { Auto = 0, Nearest = 1, Trilinear = 2 };

// The `mode` parameter (dvr | isosurface) with the method's description.
ParameterSpec lhistModeParameter(const char* description);
// occlusion, bleeding, ambient, diffuse, specular, shininess, phaseG,
// fadeLow, fadeHigh, interpolation, threshold, offset.
std::vector<ParameterSpec> lhistShadingParameters();

LhistMode lhistMode(const ParameterValues& values);

// Where the shader reads the environment terms from: lhist's cluster-id
// volume and per-cluster table, or reference-bleed's two per-voxel
// environment volumes (forward, backward hemisphere).
struct LhistEnvironmentSource {
    unsigned firstTexture = 0;   // cluster ids | forward environment
    unsigned secondTexture = 0;  // cluster table | backward environment
    glm::ivec3 dims{0};
    bool perVoxelVolumes = false;
    float glowGain = 0.0f;  // 1 - 1/h_max; 0 without glow (lhist only)
};

// Defines and uniforms of the lhist shading for drawRaycast.
RaycastExtension lhistShadingExtension(const ParameterValues& values, double stepRatio,
                                       const LhistEnvironmentSource& source);

}  // namespace obscura
