#include "render/methods/LhistShading.h"

#include "obscura/gpu/GlProgram.h"
#include "render/GradientSource.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"

namespace obscura {

ParameterSpec lhistModeParameter(const char* description) {
    return {"mode", ParameterType::Enum, 0.0, 0.0, {0.0}, {"dvr", "isosurface"}, description};
}

std::vector<ParameterSpec> lhistShadingParameters() {
    return {
        {"occlusion", ParameterType::Float, 0.0, 2.0, {1.0}, {}, "Scale of O_env"},
        {"bleeding",
         ParameterType::Float,
         0.0,
         2.0,
         {1.0},
         {},
         "Colour bleeding: scale of O_env as the interpolant from the TF colour to the "
         "environment's colour (0: occlusion only)"},
        {"ambient", ParameterType::Float, 0.0, 1.0, {0.25}, {}, "Ambient reflection"},
        {"diffuse", ParameterType::Float, 0.0, 2.0, {0.75}, {}, "Diffuse (Lambert) reflection"},
        {"specular", ParameterType::Float, 0.0, 2.0, {0.35}, {}, "Specular reflection"},
        {"shininess", ParameterType::Float, 1.0, 256.0, {32.0}, {}, "Blinn-Phong exponent"},
        {"phaseG",
         ParameterType::Float,
         -0.9,
         0.9,
         {0.0},
         {},
         "Henyey-Greenstein anisotropy g of light against view in homogeneous regions (> 0: "
         "brighter looking towards the light)"},
        {"fadeLow",
         ParameterType::Float,
         0.0,
         0.5,
         {0.004},
         {},
         "Gradient magnitude (per voxel, f in [0,1]) below which a region is homogeneous: "
         "both hemispheres and the phase function"},
        {"fadeHigh",
         ParameterType::Float,
         0.0,
         0.5,
         {0.04},
         {},
         "Gradient magnitude above which a sample is a surface: the open hemisphere and Lambert"},
        {"interpolation",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"auto", "nearest", "trilinear"},
         "Environment entries at a sample: the nearest voxel's (2 fetches) or the 8 "
         "neighbours' blended (16); auto: nearest per DVR sample, trilinear at the isosurface "
         "hit"},
        {"threshold",
         ParameterType::Float,
         0.01,
         0.99,
         {0.5},
         {},
         "Isosurface mode: accumulated opacity that marks the first hit"},
        {"offset",
         ParameterType::Float,
         0.0,
         4.0,
         {1.0},
         {},
         "Isosurface mode: voxels out along the outward normal where O_env is looked up (0: at "
         "the hit, as the paper; 1 leaves the surface layer's own voxels out of the open "
         "hemisphere)"},
        // The ray's own scalar lookup (docs/methods/baselines.md "Reconstruction").
        reconstructionParameter(),
        gradientsParameter(),
    };
}

LhistMode lhistMode(const ParameterValues& values) {
    return static_cast<LhistMode>(static_cast<int>(values.number("mode")));
}

RaycastExtension lhistShadingExtension(const ParameterValues& v, double stepRatio,
                                       const LhistEnvironmentSource& source) {
    const LhistMode mode = lhistMode(v);
    const auto interpolation =
        static_cast<LhistInterpolation>(static_cast<int>(v.number("interpolation")));
    const bool trilinear =
        interpolation == LhistInterpolation::Trilinear ||
        (interpolation == LhistInterpolation::Auto && mode == LhistMode::Isosurface);

    RaycastExtension extension;
    extension.defines = {{"SHADING_LHIST", "1"}};
    if (source.perVoxelVolumes) extension.defines.push_back({"LHIST_ENVIRONMENT_VOLUMES", "1"});
    if (mode == LhistMode::Isosurface) extension.defines.push_back({"LHIST_ISOSURFACE", "1"});
    if (source.glowGain > 0.0f) extension.defines.push_back({"LHIST_GLOW", "1"});
    if (trilinear) extension.defines.push_back({"LHIST_TRILINEAR", "1"});
    const float occlusion = static_cast<float>(v.number("occlusion"));
    const float bleeding = static_cast<float>(v.number("bleeding"));
    const float phaseG = static_cast<float>(v.number("phaseG"));
    const float threshold = static_cast<float>(v.number("threshold"));
    const float offset = static_cast<float>(v.number("offset"));
    extension.bind = [=](const GlProgram& p) {
        glBindTextureUnit(BINDING_LHIST_IDS, source.firstTexture);
        glBindTextureUnit(BINDING_LHIST_TABLE, source.secondTexture);
        p.set("uLhistDims", source.dims);
        p.set("uLhistOcclusion", occlusion);
        p.set("uLhistBleeding", bleeding);
        p.set("uLhistPhaseG", phaseG);
        p.set("uLhistGlowGain", source.glowGain);
        p.set("uLhistStepRatio", static_cast<float>(stepRatio));
        if (mode == LhistMode::Isosurface) {
            p.set("uFirstHitThreshold", threshold);
            p.set("uLhistOffset", offset);
        }
        // Glow lights up voxels the TF leaves transparent, which empty-space
        // skipping would leap over.
        if (source.glowGain > 0.0f) p.set("uSkipEmpty", 0);
    };
    return extension;
}

}  // namespace obscura
