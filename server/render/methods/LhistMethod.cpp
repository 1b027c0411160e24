#include "render/methods/LhistMethod.h"

#include <algorithm>

#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "render/CoreStructures.h"
#include "render/RaycastPass.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/lhist/LhistAccess.h"
#include "render/lhist/LhistTable.h"
#include "render/methods/LhistShading.h"

namespace obscura {
namespace {

const StructureDeclaration& clusterIdsDeclaration() {
    static const StructureDeclaration d{"cluster-id volume",
                                        INVALIDATED_BY_VOLUME | INVALIDATED_BY_PARAMETERS,
                                        "4 B/voxel (RG16UI, both hemispheres)"};
    return d;
}

const StructureDeclaration& environmentTableDeclaration() {
    // Built from the volume's histograms, so the volume keys it too.
    static const StructureDeclaration d{
        "environment table",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "32 B/cluster (RGBA32F x 2 rows; 64 KiB at nc 2048)"};
    return d;
}

std::string tableKey(const Scene& scene, const LhistParameters& parameters,
                     const LhistGlowMap& glow) {
    return StructureKey(scene, "lhist-table", environmentTableDeclaration())
        .with("lhist", parameters.cacheKey())
        .with("glow", glow.hMax)
        .with("glowLow", glow.low)
        .with("glowHigh", glow.high)
        .str();
}

}  // namespace

const std::vector<ParameterSpec>& LhistMethod::parameters() const {
    static const std::vector<ParameterSpec> schema = [] {
        std::vector<ParameterSpec> list = {
            lhistModeParameter(
                "DVR: every sample shaded with E_env/O_env (colour bleeding, luminance min(1 - O, "
                "Lambert)); isosurface: Eq. 6 ambient term 1 - O_env at the first hit"),
            {"radius",
             ParameterType::Int,
             1.0,
             32.0,
             {4.0},
             {},
             "Sphere radius r in voxels of the local histograms (changing it reruns the "
             "preprocessing)"},
            {"clusters",
             ParameterType::Int,
             1.0,
             4096.0,
             {2048.0},
             {},
             "nc: histogram clusters, 256..2048 in the paper (changing it reruns the "
             "preprocessing)"},
        };
        for (ParameterSpec& spec : lhistShadingParameters()) list.push_back(std::move(spec));
        const std::vector<ParameterSpec> glow = {
            {"glow",
             ParameterType::Float,
             1.0,
             32.0,
             {1.0},
             {},
             "h_max of the glow map (1: no glow); values in [glowLow, glowHigh] weigh h_max in "
             "E_env/O_env and give transparent voxels near them opacity"},
            {"glowLow", ParameterType::Float, 0.0, 1.0, {0.0}, {}, "Glow map: lowest glowing f"},
            {"glowHigh", ParameterType::Float, 0.0, 1.0, {0.0}, {}, "Glow map: highest glowing f"},
        };
        list.insert(list.end(), glow.begin(), glow.end());
        return list;
    }();
    return schema;
}

std::vector<StructureDeclaration> LhistMethod::structures() const {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back({"local-histogram clusters (host; disk cache)",
                    INVALIDATED_BY_VOLUME | INVALIDATED_BY_PARAMETERS,
                    "4 B/voxel + nc x bins x 4 B (2 MiB at nc 2048, 256 bins)"});
    list.push_back(clusterIdsDeclaration());
    list.push_back(environmentTableDeclaration());
    list.push_back(core_structures::referenceStepTransferFunctionTable());
    return list;
}

std::string LhistMethod::clusterIdsKey(const Scene& scene, const LhistParameters& parameters) {
    return StructureKey(scene, "lhist-ids", clusterIdsDeclaration())
        .with("lhist", parameters.cacheKey())
        .str();
}

LhistParameters LhistMethod::preprocessingParameters(const ParameterValues& values) {
    LhistParameters parameters;
    parameters.radius = static_cast<int>(values.number("radius"));
    parameters.clusters = static_cast<int>(values.number("clusters"));
    return parameters;
}

Status LhistMethod::render(RenderContext& context, FrameTarget& target) {
    const ParameterValues& v = context.scene().parameters;
    const LhistParameters parameters = preprocessingParameters(v);
    auto available = lhistPreprocessing(context, parameters);
    if (!available) return available.error();
    if (available->failed) return makeError("lhist preprocessing: " + available->message);
    if (!available->ready) {
        // Still computing in the background: plain Blinn-Phong meanwhile.
        context.setStat("lhistPending", available->fraction);
        return drawRaycast(context, target, RaycastShading::Phong, phongParametersFrom(v));
    }
    return drawWith(context, target, *available->ready, parameters);
}

Status LhistMethod::drawWith(RenderContext& context, FrameTarget& target,
                             const ClusteredHistograms& histograms,
                             const LhistParameters& parameters) {
    const Scene& scene = context.scene();
    const ParameterValues& v = scene.parameters;
    if (histograms.dims != scene.volume->dims)
        return makeError("lhist: the preprocessing result is for another volume size");
    if (histograms.clusters < 1 || histograms.bins < 1)
        return makeError("lhist: the preprocessing result has no clusters");

    const std::string idsKey = clusterIdsKey(scene, parameters);
    auto ids = context.cache().getOrBuild<LhistClusterIdTexture>(
        idsKey, [&]() -> Result<std::shared_ptr<LhistClusterIdTexture>> {
            return LhistClusterIdTexture::build(histograms);
        });
    if (!ids) return ids.error();
    context.noteUse(idsKey, (*ids)->memoryBytes());

    const LhistMode mode = lhistMode(v);
    LhistGlowMap glow;
    if (mode == LhistMode::Dvr) {
        glow.hMax = static_cast<float>(v.number("glow"));
        glow.low = static_cast<float>(v.number("glowLow"));
        glow.high = static_cast<float>(v.number("glowHigh"));
    }
    const bool glowing = glow.hMax > 1.0f && glow.high >= glow.low;
    if (!glowing) glow = {};  // one table for every "no glow" setting

    const std::string envKey = tableKey(scene, parameters, glow);
    auto table = context.cache().getOrBuild<LhistTableTexture>(
        envKey, [&]() -> Result<std::shared_ptr<LhistTableTexture>> {
            const auto tf = context.voxelStepTransferFunctionTexture();
            return LhistTableTexture::build(
                histograms, tf->table(),
                fullHemisphereMass(histograms.radius, scene.volume->spacing), glow);
        });
    if (!table) return table.error();
    context.noteUse(envKey, (*table)->memoryBytes());
    context.setStat("lhistTableMs", (*table)->computeMs());
    context.setStat("lhistClusters", histograms.clusters);

    LhistEnvironmentSource source;
    source.firstTexture = (*ids)->texture().id();
    source.secondTexture = (*table)->texture().id();
    source.dims = (*ids)->dims();
    source.glowGain = glowing ? 1.0f - 1.0f / glow.hMax : 0.0f;
    const RaycastExtension extension = lhistShadingExtension(v, context.stepRatio(), source);
    return drawRaycast(context, target, RaycastShading::Phong, phongParametersFrom(v), &extension);
}

}  // namespace obscura
