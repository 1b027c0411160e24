#include "render/RaycastPass.h"

#include <algorithm>
#include <cmath>

#include "obscura/render/SampleCount.h"
#include "render/BandScissor.h"
#include "render/BrickGrid.h"
#include "render/CoreStructures.h"
#include "render/GradientSource.h"
#include "render/GradientVolume.h"
#include "render/PassAccumulation.h"
#include "render/RayCounters.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/bricks/BrickedRaycast.h"
#include "render/mesh/MeshRasterPass.h"

namespace obscura {

PhongParameters phongParametersFrom(const ParameterValues& values) {
    PhongParameters phong;
    phong.ambient = static_cast<float>(values.number("ambient"));
    phong.diffuse = static_cast<float>(values.number("diffuse"));
    phong.specular = static_cast<float>(values.number("specular"));
    phong.shininess = static_cast<float>(values.number("shininess"));
    phong.fadeLow = static_cast<float>(values.number("fadeLow"));
    phong.fadeHigh = static_cast<float>(values.number("fadeHigh"));
    if (values.all().count("passes") != 0) phong.passes = static_cast<int>(values.number("passes"));
    return phong;
}

std::int64_t maxRaySamples(const RenderContext& context) {
    // No ray crosses more of the volume than its diagonal (the clip box lies
    // inside it), so this bounds every march whatever the camera distance.
    return raySampleBound(glm::length(glm::dvec3(context.scene().boxSize())), context.stepWorld());
}

void setRayUniforms(const GlProgram& program, const RenderContext& context,
                    const FrameTarget& target) {
    const Scene& scene = context.scene();
    const Camera& camera = scene.camera;
    // The shaders work in the volume's local frame: move the camera there
    // (the rotation is orthogonal, so its inverse is its transpose).
    const glm::mat3 toLocal = glm::transpose(scene.volumeToWorld());
    program.set("uViewport", glm::vec2(target.width(), target.height()));
    program.set("uEye", toLocal * camera.eye);
    program.set("uForward", toLocal * camera.forward());
    program.set("uRight", toLocal * camera.right());
    program.set("uUp", toLocal * camera.trueUp());
    program.set("uTanHalfFovY", std::tan(glm::radians(camera.fovYDegrees) * 0.5f));
    program.set("uOrthographic", camera.projection == Projection::Orthographic ? 1 : 0);
    program.set("uOrthoHalfHeight", camera.orthoHeight * 0.5f);
    program.set("uBoxSize", scene.boxSize());
    program.set("uClipMin", scene.settings.clipMin);
    program.set("uClipMax", scene.settings.clipMax);
    program.set("uClipPlane", scene.settings.clipPlane);
    program.set("uStep", context.stepWorld());
    program.set("uMaxSamples", static_cast<int>(maxRaySamples(context)));
    // 0: every ray at mid-step; 1: a per-pixel hash; 2: interleaved 2x2
    // (raycast.frag, RenderSettings::interleavedJitter).
    const int jitter = !scene.settings.jitter ? 0 : scene.settings.interleavedJitter ? 2 : 1;
    program.set("uJitter", jitter);
    glProgramUniform1ui(program.id(), program.uniform("uFrameIndex"), scene.settings.frameIndex);
    program.set("uBackground", scene.settings.background);
}

void noteInterleavedJitter(RenderContext& context) {
    const RenderSettings& settings = context.scene().settings;
    if (settings.jitter && settings.interleavedJitter) context.setStat("interleavedJitter", 1.0);
}

void noteStillRefinable(RenderContext& context) {
    context.setStat("stillRefinable", 1.0);
}

namespace {

// A frame drawn on the fly while the stored gradient builds in steps:
// refined like a progressive frame until it is in (as lightvol's preview,
// RenderService::progressiveProgress). A later pass of a final frame
// (imageOnBatchEnd) would send the same picture again: it only advances
// the build, and the caller returns (true).
bool noteGradientBuild(RenderContext& context, double progress) {
    context.setStat("gradientBuildProgress", progress);
    context.setStat("samples", 1.0);
    context.setStat("converged", 0.0);
    context.setStat("buildProgress", progress);
    if (!context.scene().imageOnBatchEnd) return false;
    context.setStat("batchComplete", 0.0);
    context.setStat("structureOnly", 1.0);  // no rows drawn: not the rows' cost
    context.skipImage();
    return true;
}

}  // namespace

void setPhongUniforms(const GlProgram& p, const Scene& scene, const PhongParameters& phong) {
    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    p.set("uInvRelSpacing", glm::vec3(minSpacing / spacing));
    p.set("uLightDir", scene.toLightLocal());
    p.set("uLightColor", scene.light.color * scene.light.intensity);
    p.set("uAmbient", phong.ambient);
    p.set("uDiffuse", phong.diffuse);
    p.set("uSpecular", phong.specular);
    p.set("uShininess", phong.shininess);
    p.set("uFadeLow", phong.fadeLow);
    p.set("uFadeHigh", std::max(phong.fadeHigh, phong.fadeLow + 1e-5f));
}

std::vector<StructureDeclaration> raycastStructures(RaycastShading shading) {
    std::vector<StructureDeclaration> list = {
        core_structures::scalarVolume(),
        core_structures::transferFunctionTable(),
        core_structures::brickMinMax(),
        core_structures::occupancyGrid(),
    };
    if (shading == RaycastShading::Phong) list.push_back(core_structures::gradientVolume());
    list.push_back(core_structures::passAccumulation());
    return list;
}

Status drawRaycast(RenderContext& context, FrameTarget& target, RaycastShading shading,
                   const PhongParameters& phong, const RaycastExtension* extension) {
    const Scene& scene = context.scene();
    const bool lit = shading == RaycastShading::Phong;
    // A bricked volume draws from its pyramid; methods that extend the pass
    // and scenes with meshes draw the proxy volume (scene.volume).
    if (scene.bricked && !extension && scene.meshes.empty())
        return drawBrickedRaycast(context, target, lit, phong);
    const RowBand rows = extension && extension->rows ? *extension->rows : scene.rows;
    // A large volume's stored gradient may be building in steps: until it
    // is complete the frame takes it on the fly, the same image.
    std::shared_ptr<GradientVolume> gradient;
    if (lit && !gradientsOnTheFly(gradientSourceOf(scene.parameters), *scene.volume,
                                  context.cache().budgetBytes())) {
        auto acquired = context.gradientVolumeInSteps(rows.whole() || rows.begin == 0);
        if (!acquired) return acquired.error();
        gradient = acquired->volume;
        if (!gradient && noteGradientBuild(context, acquired->progress)) return {};
    }
    const bool storedGradient = gradient != nullptr;
    std::vector<ShaderDefine> defines;
    if (lit) defines.push_back({"SHADING_PHONG", "1"});
    if (lit && !storedGradient) defines.push_back({"GRADIENT_ON_THE_FLY", "1"});
    if (scene.settings.countRaySamples) defines.push_back({"RAYCAST_COUNT_SAMPLES", "1"});
    for (ShaderDefine& d : reconstructionDefines(reconstructionOf(scene.parameters), *scene.volume))
        defines.push_back(std::move(d));
    if (extension)
        defines.insert(defines.end(), extension->defines.begin(), extension->defines.end());
    // A band of the frame draws (and clears) only its rows: each pixel is
    // its own ray, so the bands put together are the whole frame.
    const BandScissor band(rows, target);
    // Scene meshes, unless the extension composites them itself (vao/vct):
    // depth-correct compositing, no AO (docs/meshes.md).
    std::shared_ptr<MeshSurfaceBuffers> meshes;
    const bool extensionDrawsMeshes =
        std::any_of(defines.begin(), defines.end(),
                    [](const ShaderDefine& d) { return d.name == "MESH_DEPTH"; });
    if (!scene.meshes.empty() && !extensionDrawsMeshes) {
        auto drawn = drawMeshSurfaces(context, target.width(), target.height());
        if (!drawn) return drawn.error();
        meshes = *drawn;
        defines.push_back({"MESH_DEPTH", "1"});
    }
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "raycast.frag"}}, defines);
    if (!program) return program.error();
    const GlProgram& p = **program;

    // Acquire (and possibly build) every structure before binding anything:
    // builds run their own passes and leave their own bindings.
    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    const auto tf = context.transferFunctionTexture();
    std::shared_ptr<OccupancyGrid> occupancy;
    if (scene.settings.emptySpaceSkipping) occupancy = context.occupancyGrid();

    setRayUniforms(p, context, target);
    noteInterleavedJitter(context);
    noteStillRefinable(context);
    p.set("uValueScale", (*scalar)->valueScale());
    p.set("uValueBias", (*scalar)->valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uTermination",
          scene.settings.earlyTermination ? scene.settings.terminationOpacity : 2.0f);
    glBindTextureUnit(BINDING_TRANSFER_FUNCTION, tf->texture().id());

    if (storedGradient)
        glBindTextureUnit(BINDING_GRADIENT, gradient->texture().id());
    else
        glBindTextureUnit(BINDING_VOLUME, (*scalar)->texture().id());
    if (lit) {
        setPhongUniforms(p, scene, phong);
        context.setStat("gradientOnTheFly", storedGradient ? 0.0 : 1.0);
    }

    if (occupancy) {
        glBindTextureUnit(BINDING_OCCUPANCY, occupancy->texture().id());
        p.set("uSkipEmpty", 1);
        p.set("uBrickScale", glm::vec3(scene.volume->dims) / static_cast<float>(BRICK_SIZE));
        p.set("uBrickGrid", occupancy->gridDims());
    } else {
        p.set("uSkipEmpty", 0);
    }

    if (meshes) bindMeshSurfaces(p, scene, *meshes);
    if (extension && extension->bind) extension->bind(p);

    GlBuffer counters;
    if (scene.settings.countRaySamples) counters = bindRayCounters();

    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    const int passes = std::clamp(phong.passes, 1, 64) * scene.settings.passFactor;
    const Status drawn =
        drawPasses(context, target, passes, [&](int k, const std::function<void()>& output) {
            p.use();  // structure builds above may have bound their own programs
            p.set("uPassOffset", scene.settings.passStart(k, passes));
            output();
            context.drawFullscreenTriangle();
        });
    glUseProgram(0);
    if (!drawn) return drawn;
    context.setStat("raycastPasses", passes);
    if (counters) {
        readRayCounters(context, counters);
        context.setStat("raySampleBound", static_cast<double>(maxRaySamples(context)));
    }
    return {};
}

}  // namespace obscura
