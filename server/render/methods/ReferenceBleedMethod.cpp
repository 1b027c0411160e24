#include "render/methods/ReferenceBleedMethod.h"

#include <chrono>
#include <cstdio>

#include "obscura/render/RenderContext.h"
#include "render/RaycastPass.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/reference/BleedEnvironment.h"

namespace obscura {
namespace {

enum class BleedMode { Dvr = 0, Isosurface = 1 };
enum class BleedInterpolation { Auto = 0, Nearest = 1, Trilinear = 2 };

BleedEnvironmentParameters environmentParameters(const ParameterValues& v) {
    BleedEnvironmentParameters parameters;
    parameters.weighting = static_cast<BleedWeighting>(static_cast<int>(v.number("weighting")));
    parameters.radius = static_cast<int>(v.number("radius"));
    parameters.directions = static_cast<int>(v.number("directions"));
    parameters.stepVoxels = static_cast<float>(v.number("rayStep"));
    parameters.openOffset = static_cast<float>(v.number("openOffset"));
    parameters.fadeLow = static_cast<float>(v.number("fadeLow"));
    parameters.fadeHigh = static_cast<float>(v.number("fadeHigh"));
    return parameters;
}

// Under the volume's prefix, so closing the volume drops it; the TF hash and
// every parameter of the gathering key it.
std::string environmentKey(const Scene& scene, const BleedEnvironmentParameters& p) {
    char buffer[256];
    std::snprintf(
        buffer, sizeof buffer,
        "volume/%016llx/reference-bleed/w%d/r%d/d%d/h%.6g/o%.6g/f%.6g,%.6g/b%d/tf/%016llx",
        static_cast<unsigned long long>(scene.volumeId), static_cast<int>(p.weighting), p.radius,
        p.directions, static_cast<double>(p.stepVoxels), static_cast<double>(p.openOffset),
        static_cast<double>(p.fadeLow), static_cast<double>(p.fadeHigh), p.bins,
        static_cast<unsigned long long>(scene.transferFunction.hash()));
    return buffer;
}

}  // namespace

const std::vector<ParameterSpec>& ReferenceBleedMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = {
        {"mode",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"dvr", "isosurface"},
         "As lhist's: DVR shades every sample with E_env/O_env, isosurface the first hit (Eq. 6)"},
        {"weighting",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"transmittance", "histogram"},
         "transmittance: rays composite the TF-applied voxels front to back (O = 1 - T(r), E = "
         "sum T a c); histogram: lhist's 1/d^2 sums of every voxel unclustered (lhist's limit "
         "for nc -> infinity)"},
        {"radius",
         ParameterType::Int,
         1.0,
         32.0,
         {4.0},
         {},
         "Sphere radius r in voxels of the smallest spacing (lhist's radius)"},
        {"directions",
         ParameterType::Int,
         16.0,
         4096.0,
         {256.0},
         {},
         "transmittance: rays per voxel over the whole sphere (Fibonacci set), split into the "
         "two hemispheres"},
        {"rayStep",
         ParameterType::Float,
         0.05,
         1.0,
         {0.25},
         {},
         "transmittance: quadrature step of the rays in voxels"},
        {"openOffset",
         ParameterType::Float,
         0.0,
         4.0,
         {0.0},
         {},
         "transmittance: voxels out along the outward normal where the open hemisphere's rays "
         "start at surfaces (0: the voxel centre, lhist's placement; 1: outside a face's own "
         "layer, which otherwise occludes it)"},
        {"occlusion", ParameterType::Float, 0.0, 2.0, {1.0}, {}, "Scale of O_env (lhist's)"},
        {"bleeding",
         ParameterType::Float,
         0.0,
         2.0,
         {1.0},
         {},
         "Colour bleeding: scale of O_env as the interpolant to the environment's colour"},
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
         "Henyey-Greenstein anisotropy in homogeneous regions (lhist's)"},
        {"fadeLow",
         ParameterType::Float,
         0.0,
         0.5,
         {0.004},
         {},
         "Gradient magnitude below which a region is homogeneous (lhist's)"},
        {"fadeHigh",
         ParameterType::Float,
         0.0,
         0.5,
         {0.04},
         {},
         "Gradient magnitude above which a sample is a surface (lhist's)"},
        {"interpolation",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"auto", "nearest", "trilinear"},
         "Entries at a sample, as lhist's: nearest voxel, or the 8 neighbours blended; auto: "
         "nearest per DVR sample, trilinear at the isosurface hit"},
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
         "Isosurface mode: voxels out along the outward normal where O_env is looked up"},
    };
    return schema;
}

std::vector<StructureDeclaration> ReferenceBleedMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(
        {"environment volumes (E_env, O_env of both hemispheres; CPU-gathered)",
         INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
         "32 B/voxel (2 x RGBA32F)"});
    list.push_back(
        {"transfer-function table (reference step)", INVALIDATED_BY_TRANSFER_FUNCTION, "64 KiB"});
    return list;
}

Status ReferenceBleedMethod::render(RenderContext& context, FrameTarget& target) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;
    const BleedEnvironmentParameters parameters = environmentParameters(v);
    const std::string key = environmentKey(scene, parameters);
    auto environment = context.cache().getOrBuild<BleedEnvironmentTexture>(
        key, [&]() -> Result<std::shared_ptr<BleedEnvironmentTexture>> {
            const auto start = std::chrono::steady_clock::now();
            const auto tf = context.voxelStepTransferFunctionTexture();
            auto gathered = computeBleedEnvironment(*scene.volume, tf->table(), parameters);
            if (!gathered) return gathered.error();
            const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            return BleedEnvironmentTexture::build(*gathered, ms);
        });
    if (!environment) return environment.error();
    context.noteUse(key, (*environment)->memoryBytes());
    context.setStat("referenceBleedMs", (*environment)->computeMs());

    const auto mode = static_cast<BleedMode>(static_cast<int>(v.number("mode")));
    const auto interpolation =
        static_cast<BleedInterpolation>(static_cast<int>(v.number("interpolation")));
    const bool trilinear =
        interpolation == BleedInterpolation::Trilinear ||
        (interpolation == BleedInterpolation::Auto && mode == BleedMode::Isosurface);

    // lhist's shading (shaders/lhist_shade.glsl) with the gathered entries in
    // place of its cluster table: the same defines and uniforms as LhistMethod.
    RaycastExtension extension;
    extension.defines = {{"SHADING_LHIST", "1"}, {"LHIST_ENVIRONMENT_VOLUMES", "1"}};
    if (mode == BleedMode::Isosurface) extension.defines.push_back({"LHIST_ISOSURFACE", "1"});
    if (trilinear) extension.defines.push_back({"LHIST_TRILINEAR", "1"});
    extension.bind = [&](const GlProgram& p) {
        glBindTextureUnit(BINDING_LHIST_IDS, (*environment)->forward().id());
        glBindTextureUnit(BINDING_LHIST_TABLE, (*environment)->backward().id());
        p.set("uLhistDims", (*environment)->dims());
        p.set("uLhistOcclusion", static_cast<float>(v.number("occlusion")));
        p.set("uLhistBleeding", static_cast<float>(v.number("bleeding")));
        p.set("uLhistPhaseG", static_cast<float>(v.number("phaseG")));
        p.set("uLhistGlowGain", 0.0f);
        p.set("uLhistStepRatio", static_cast<float>(context.stepRatio()));
        if (mode == BleedMode::Isosurface) {
            p.set("uFirstHitThreshold", static_cast<float>(v.number("threshold")));
            p.set("uLhistOffset", static_cast<float>(v.number("offset")));
        }
    };
    return drawRaycast(context, target, RaycastShading::Phong, phongParametersFrom(v), &extension);
}

}  // namespace obscura
