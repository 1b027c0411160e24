#include "render/ao/VolumeAoPass.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "obscura/render/MeshSource.h"
#include "obscura/render/SampleCount.h"
#include "obscura/render/StructureKey.h"
#include "render/BrickGrid.h"
#include "render/CoreStructures.h"
#include "render/RaycastPass.h"
#include "render/GradientSource.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/ao/AoScreenBuffers.h"
#include "render/ao/BilateralBlur.h"
#include "render/ao/OpacityVolume.h"
#include "render/ao/OpacityVolumeLevel.h"
#include "render/mesh/MeshRasterPass.h"

namespace obscura {
namespace {

constexpr int RESOLUTION_FACTORS[] = {1, 2, 4};
constexpr int RESOLUTION_AUTO = 3;  // the schema's "auto"

const StructureDeclaration& opacityVolumeDeclaration(bool mipmapped) {
    // The resolution factor is a parameter: it keys the volume too.
    static const StructureDeclaration plain{
        "opacity volume",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "2 B/voxel / factor^3 (R16F)"};
    static const StructureDeclaration mips{
        "opacity volume with mip pyramid",
        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_PARAMETERS,
        "2.29 B/voxel / factor^3 (R16F + mips)"};
    return mipmapped ? mips : plain;
}

const StructureDeclaration& aoBuffersDeclaration() {
    static const StructureDeclaration d{"AO buffers (colour, raw and blurred AO)",
                                        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION |
                                            INVALIDATED_BY_CAMERA | INVALIDATED_BY_VIEWPORT |
                                            INVALIDATED_BY_LIGHT | INVALIDATED_BY_PARAMETERS |
                                            INVALIDATED_BY_STEP,
                                        "36 B/pixel, rebuilt every frame"};
    return d;
}

// GL rows [firstRow, firstRow + rowCount) of the target.
Status composite(ProgramCache& programs, AoScreenBuffers& buffers, const GlTexture& ao,
                 FrameTarget& target, const Scene& scene, const VolumeAoSettings& s, int firstRow,
                 int rowCount) {
    auto program = programs.get({{GL_COMPUTE_SHADER, "vao_composite.comp"}});
    if (!program) return program.error();
    const GlProgram& p = **program;
    p.use();
    glProgramUniform2i(p.id(), p.uniform("uSize"), target.width(), target.height());
    glProgramUniform2i(p.id(), p.uniform("uRows"), firstRow, rowCount);
    p.set("uBackground", scene.settings.background);
    p.set("uStrength", static_cast<float>(s.strength));
    p.set("uOutputAo", s.outputAo ? 1 : 0);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT |
                    GL_FRAMEBUFFER_BARRIER_BIT);
    glBindTextureUnit(BINDING_VAO_COLOR, buffers.color().color().id());
    glBindTextureUnit(BINDING_VAO_AO, ao.id());
    glBindImageTexture(IMAGE_VAO_OUT, target.color().id(), 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glDispatchCompute((static_cast<GLuint>(target.width()) + 7) / 8,
                      (static_cast<GLuint>(rowCount) + 7) / 8, 1);
    // The frame is read back (or encoded) from the target next.
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA8);
    glUseProgram(0);
    return {};
}

}  // namespace

std::vector<ParameterSpec> commonAoParameters(int defaultBlurRadius) {
    return {
        {"distance",
         ParameterType::Float,
         1.0,
         64.0,
         {12.0},
         {},
         "Maximum AO distance R in voxels of the smallest spacing (reference-ao's radius)"},
        {"offset",
         ParameterType::Float,
         0.0,
         4.0,
         {0.0},
         {},
         "Offset in voxels of the AO rays' origin along the normal so that they leave the own "
         "voxel (birger2012: 1, right for opaque surfaces); 0 integrates from the shaded point "
         "as reference-ao does, which counts the semi-transparent medium around it"},
        {"resolution",
         ParameterType::Enum,
         0.0,
         0.0,
         {3.0},
         {"full", "half", "quarter", "auto"},
         "Opacity-volume resolution per axis (box-averaged opacity): memory / 1, 8, 64; auto: "
         "full unless it would take over a quarter of the GPU budget, then the finest that "
         "fits (stat opacityVolumeFactor)"},
        {"weighting",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"uniform", "cosine"},
         "Mean over directions uniform in solid angle (reference-ao's obscurance) or cosine "
         "weighted (Eq. 3 of birger2012)"},
        {"attenuation",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"none", "linear"},
         "Distance attenuation tau of Eq. 3 of birger2012: none (every occluder within R "
         "counts fully, as reference-ao's obscurance) or linear, occlusion at distance s "
         "weighted by 1 - s / R"},
        {"blurRadius",
         ParameterType::Int,
         0.0,
         8.0,
         {static_cast<double>(defaultBlurRadius)},
         {},
         "Bilateral blur radius in pixels (0: off)"},
        {"blurDepth",
         ParameterType::Float,
         0.1,
         16.0,
         {2.0},
         {},
         "Depth sigma of the bilateral blur in voxels: neighbours this much nearer or farther "
         "count e^-0.5 as much"},
        {"threshold",
         ParameterType::Float,
         0.01,
         0.99,
         {0.5},
         {},
         "Accumulated opacity that marks the first hit, where AO is evaluated"},
        {"strength", ParameterType::Float, 0.0, 1.0, {1.0}, {}, "Blend from no AO (0) to full (1)"},
        {"output",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"shaded", "ao"},
         "Colour modulated by the visibility V, or V as grey (1 where nothing is hit)"},
        {"countSamples",
         ParameterType::Bool,
         0.0,
         1.0,
         {0.0},
         {},
         "Count the AO rays' opacity fetches and occupancy lookups into the frame stats "
         "aoFetches, aoLookups, aoHitPixels (costs a readback per frame)"},
        {"lighting",
         ParameterType::Enum,
         0.0,
         0.0,
         {0.0},
         {"emission", "phong"},
         "Composite unshaded TF colour (reference-ao's optical model) or Blinn-Phong"},
        // The ray's own scalar lookup (docs/methods/baselines.md "Reconstruction").
        reconstructionParameter(),
        gradientsParameter(),
    };
}

VolumeAoSettings readCommonAoSettings(const ParameterValues& v) {
    VolumeAoSettings s;
    s.distanceVoxels = v.number("distance");
    s.offsetVoxels = v.number("offset");
    const int resolution = static_cast<int>(v.number("resolution"));
    s.factor = resolution == RESOLUTION_AUTO ? 0 : RESOLUTION_FACTORS[std::clamp(resolution, 0, 2)];
    s.cosine = v.number("weighting") == 1.0;
    s.attenuated = v.number("attenuation") == 1.0;
    s.blurRadius = static_cast<int>(v.number("blurRadius"));
    s.blurDepthVoxels = v.number("blurDepth");
    s.threshold = v.number("threshold");
    s.strength = v.number("strength");
    s.outputAo = v.number("output") == 1.0;
    s.phong = v.number("lighting") == 1.0;
    s.countSamples = v.flag("countSamples");
    return s;
}

std::vector<StructureDeclaration> volumeAoStructures(bool mipmapped) {
    auto list = raycastStructures(RaycastShading::Phong);
    list.push_back(core_structures::referenceStepTransferFunctionTable());
    list.push_back(opacityVolumeDeclaration(mipmapped));
    list.push_back(aoBuffersDeclaration());
    list.push_back(core_structures::meshVertices());
    return list;
}

std::string volumeAoOpacityKey(const Scene& scene, int factor, bool mipmapped) {
    StructureKey key(scene, "opacity", opacityVolumeDeclaration(mipmapped));
    key.with("factor", factor).with("mips", mipmapped ? "1" : "0");
    // Meshes are merged into the opacity volume: they key it too.
    if (const std::uint64_t meshHash = meshOcclusionHash(scene.meshes); meshHash != 0)
        key.withHex("meshes", meshHash);
    return key.str();
}

Status drawVolumeAo(RenderContext& context, FrameTarget& target, const VolumeAoSettings& settings) {
    const Scene& scene = context.scene();
    const bool cones = settings.kind == VolumeAoKind::Cones;
    VolumeAoSettings s = settings;
    if (s.factor <= 0)
        s.factor = opacityVolumeFactor(scene.volume->dims, context.cache().budgetBytes(), cones);
    context.setStat("opacityVolumeFactor", s.factor);

    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    // The opacity of one reference step (one voxel), whatever the ray step.
    const auto opacityTable = context.voxelStepTransferFunctionTexture();

    const std::string key = volumeAoOpacityKey(scene, s.factor, cones);
    auto opacity = context.cache().getOrBuild<OpacityVolume>(key, [&] {
        return OpacityVolume::build(context.programs(), **scalar, *opacityTable, s.factor, cones,
                                    scene.meshes, scene.boxSize());
    });
    if (!opacity) return opacity.error();
    context.noteUse(key, (*opacity)->memoryBytes());
    context.setStat("opacityVolumeBuildMs", (*opacity)->buildMs());
    context.setStat("opacityVolumeBytes", static_cast<double>((*opacity)->memoryBytes()));

    const std::string scratchKey =
        StructureKey(scene, "ao-buffers", aoBuffersDeclaration(), REWRITTEN_EACH_FRAME)
            .viewport(target.width(), target.height())
            .str();
    auto buffers = context.cache().getOrBuild<AoScreenBuffers>(
        scratchKey, [&]() -> Result<std::shared_ptr<AoScreenBuffers>> {
            return AoScreenBuffers::create(target.width(), target.height());
        });
    if (!buffers) return buffers.error();
    context.noteUse(scratchKey, (*buffers)->memoryBytes());

    auto meshes = drawMeshSurfaces(context, target.width(), target.height());
    if (!meshes) return meshes.error();
    const bool hasMeshes = *meshes != nullptr;

    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    const double maxSpacing = std::max({spacing.x, spacing.y, spacing.z});
    const OpacityVolume& ov = **opacity;
    RaycastExtension extension;
    extension.defines = {{"VAO_FIRST_HIT", "1"}, {cones ? "VCT_CONES" : "VAO_RAYS", "1"}};
    if (hasMeshes) extension.defines.push_back({"MESH_DEPTH", "1"});
    if (s.countSamples) {
        extension.defines.push_back({"VAO_COUNT_SAMPLES", "1"});
        const GLuint zero[3] = {0, 0, 0};
        glNamedBufferSubData((*buffers)->counters().id(), 0, sizeof zero, zero);
    }
    extension.bind = [&](const GlProgram& p) {
        glBindTextureUnit(BINDING_VAO_OPACITY, ov.texture().id());
        glBindImageTexture(IMAGE_VAO_OUT, (*buffers)->raw().id(), 0, GL_FALSE, 0, GL_WRITE_ONLY,
                           GL_RGBA32F);
        if (s.countSamples)
            glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_VAO_COUNTERS,
                             (*buffers)->counters().id());
        // The Phong variant never sets the scalar mapping; the normal needs it.
        p.set("uValueScale", (*scalar)->valueScale());
        p.set("uValueBias", (*scalar)->valueBias());
        p.set("uFirstHitThreshold", static_cast<float>(s.threshold));
        p.set("uAoTexScale", ov.texScale());
        p.set("uAoDims", glm::vec3(scene.volume->dims));
        p.set("uAoSpacing", glm::vec3(spacing));
        p.set("uAoRefStep", static_cast<float>(minSpacing));
        p.set("uAoRadius", static_cast<float>(s.distanceVoxels * minSpacing));
        p.set("uAoOffset", static_cast<float>(s.offsetVoxels * minSpacing));
        p.set("uAoDirections", s.directions);
        p.set("uAoCosine", s.cosine ? 1 : 0);
        p.set("uAoAttenuated", s.attenuated ? 1 : 0);
        p.set("uAoSteps", std::max(s.steps, 1));
        // The occupancy grid knows the TF's empty bricks, not the meshes'.
        p.set("uAoSkip", s.skipEmpty && !hasMeshes ? 1 : 0);
        // A coarse texel's trilinear footprint reaches past the one-voxel
        // apron of the occupancy bricks: keep one brick of margin.
        p.set("uAoSkipMargin", s.factor > 1 ? 1 : 0);
        const double halfAngle = 0.5 * s.apertureDegrees * 3.14159265358979 / 180.0;
        p.set("uAoTanHalf", static_cast<float>(std::tan(halfAngle)));
        p.set("uAoMinCos", cones ? static_cast<float>(std::sin(halfAngle)) : 0.0f);
        p.set("uAoTexel", static_cast<float>(maxSpacing * s.factor));
        p.set("uAoMaxLevel", static_cast<float>(ov.levels() - 1));
        p.set("uAoConeStep", static_cast<float>(s.coneStep));
        // A cone step is at least half a reference step but the last.
        p.set("uAoMaxConeSteps",
              static_cast<int>(raySampleBound(s.distanceVoxels * minSpacing, 0.5 * minSpacing)));
        // A mesh's voxels reach up to one voxel past its surface, a texel's
        // trilinear footprint one texel further: start its AO rays beyond.
        p.set("uAoMeshOffset", static_cast<float>((1.5 * s.factor + 0.5) * maxSpacing));
        if (hasMeshes) bindMeshSurfaces(p, scene, **meshes);
    };
    // A band of the frame (Scene::rows): every pass but the blur is per
    // pixel, so the ray cast draws the band and the blur's apron, and the
    // blur and the composite the band alone (bit-identical to the whole).
    const int height = target.height();
    const RowBand& band = scene.rows;
    const int apron = std::max(s.blurRadius, 0);
    if (!band.whole())
        extension.rows =
            RowBand{std::max(0, band.begin - apron), std::min(height, band.end + apron)};
    const int firstGlRow = band.whole() ? 0 : height - band.end;  // GL rows count from the bottom
    const int glRows = band.whole() ? height : band.end - band.begin;
    const RaycastShading shading = s.phong ? RaycastShading::Phong : RaycastShading::None;
    if (Status st =
            drawRaycast(context, (*buffers)->color(), shading, PhongParameters{}, &extension);
        !st)
        return st;
    glBindImageTexture(IMAGE_VAO_OUT, 0, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    if (s.countSamples) {
        glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
        GLuint counts[3] = {0, 0, 0};
        glGetNamedBufferSubData((*buffers)->counters().id(), 0, sizeof counts, counts);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_VAO_COUNTERS, 0);
        context.setStat("aoFetches", counts[0]);
        context.setStat("aoLookups", counts[1]);
        context.setStat("aoHitPixels", counts[2]);
    }

    const GlTexture* ao = &(*buffers)->raw();
    if (s.blurRadius > 0) {
        if (Status st = bilateralBlur(context.programs(), (*buffers)->raw(), (*buffers)->blurred(),
                                      target.width(), height, s.blurRadius,
                                      static_cast<float>(s.blurDepthVoxels * minSpacing),
                                      firstGlRow, glRows);
            !st)
            return st;
        ao = &(*buffers)->blurred();
    }
    return composite(context.programs(), **buffers, *ao, target, scene, s, firstGlRow, glRows);
}

}  // namespace obscura
