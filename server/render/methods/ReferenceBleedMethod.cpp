#include "render/methods/ReferenceBleedMethod.h"

#include <chrono>

#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "render/CoreStructures.h"
#include "render/RaycastPass.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/methods/LhistShading.h"
#include "render/reference/BleedEnvironment.h"

namespace obscura {
namespace {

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

const StructureDeclaration& environmentDeclaration() {
    static const StructureDeclaration d{
        "environment volumes (E_env, O_env of both hemispheres; CPU-gathered)",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "32 B/voxel (2 x RGBA32F)"};
    return d;
}

// Every parameter of the gathering keys it.
std::string environmentKey(const Scene& scene, const BleedEnvironmentParameters& p) {
    return StructureKey(scene, "reference-bleed", environmentDeclaration())
        .with("w", static_cast<double>(p.weighting))
        .with("r", p.radius)
        .with("d", p.directions)
        .with("h", p.stepVoxels)
        .with("o", p.openOffset)
        .with("fl", p.fadeLow)
        .with("fh", p.fadeHigh)
        .with("b", p.bins)
        .str();
}

}  // namespace

const std::vector<ParameterSpec>& ReferenceBleedMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = [] {
        std::vector<ParameterSpec> list = {
            lhistModeParameter("As lhist's: DVR shades every sample with E_env/O_env, isosurface "
                               "the first hit (Eq. 6)"),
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
        };
        for (ParameterSpec& spec : lhistShadingParameters()) list.push_back(std::move(spec));
        return list;
    }();
    return schema;
}

std::vector<StructureDeclaration> ReferenceBleedMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(environmentDeclaration());
    list.push_back(core_structures::referenceStepTransferFunctionTable());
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

    // lhist's shading (shaders/lhist_shade.glsl) with the gathered entries in
    // place of its cluster table.
    LhistEnvironmentSource source;
    source.firstTexture = (*environment)->forward().id();
    source.secondTexture = (*environment)->backward().id();
    source.dims = (*environment)->dims();
    source.perVoxelVolumes = true;
    const RaycastExtension extension = lhistShadingExtension(v, context.stepRatio(), source);
    return drawRaycast(context, target, RaycastShading::Phong, phongParametersFrom(v), &extension);
}

}  // namespace obscura
