#include "render/bricks/BrickedRaycast.h"

#include <algorithm>
#include <cmath>

#include "obscura/render/BrickedVolume.h"
#include "obscura/render/SampleCount.h"
#include "obscura/render/StructureKey.h"
#include "render/BandScissor.h"
#include "render/CoreStructures.h"
#include "render/PassAccumulation.h"
#include "render/RayCounters.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/bricks/BrickPool.h"

namespace obscura {

namespace {

const StructureDeclaration& brickPoolDeclaration() {
    static const StructureDeclaration d{"brick pool (atlas, page table, feedback)",
                                        INVALIDATED_BY_VOLUME,
                                        "the pool's byte budget, 64^3 voxels per slot"};
    return d;
}

// The pool's key is returned in `key`: its bytes are noted after the frame
// (the atlas may grow while the frame prepares).
Result<std::shared_ptr<BrickPool>> brickPool(RenderContext& context, std::string& key) {
    const Scene& scene = context.scene();
    const BrickedRenderOptions& o = scene.bricked->options;
    // Half the GPU budget unless the volume says otherwise: the structures
    // of other methods (on the proxy) need the rest.
    const std::size_t bytes = o.poolBytes != 0 ? o.poolBytes : context.cache().budgetBytes() / 2;
    key = StructureKey(scene, "brick-pool", brickPoolDeclaration()).withHex("bytes", bytes).str();
    auto pool = context.cache().getOrBuild<BrickPool>(key, [&] {
        BrickPoolOptions options;
        options.atlasBytes = bytes;
        options.initialAtlasBytes = o.poolInitialBytes;
        options.uploadsPerFrame = o.uploadsPerFrame;
        options.loaderThreads = o.loaderThreads;
        return BrickPool::create(scene.bricked, options);
    });
    return pool;
}

std::shared_ptr<TransferFunctionTexture> tfTable(RenderContext& context, double ratio,
                                                 std::string& key) {
    const Scene& scene = context.scene();
    key =
        StructureKey(scene, "tf-table", core_structures::transferFunctionTable()).step(ratio).str();
    auto result = context.cache().getOrBuild<TransferFunctionTexture>(
        key, [&]() -> Result<std::shared_ptr<TransferFunctionTexture>> {
            return TransferFunctionTexture::build(scene.transferFunction, ratio);
        });
    context.noteUse(key, (*result)->memoryBytes());
    return *result;
}

double minOf(glm::dvec3 v) {
    return std::min({v.x, v.y, v.z});
}

void setStats(RenderContext& context, const BrickPool& pool, int level,
              const BrickFrameReport& report, bool atTarget) {
    context.setStat("brickLevel", level);
    context.setStat("bricksMissing", static_cast<double>(report.missing));
    context.setStat("bricksPending", static_cast<double>(report.pending));
    context.setStat("bricksUploaded", static_cast<double>(report.uploaded));
    context.setStat("bricksResident", pool.residentBricks());
    context.setStat("brickSlots", pool.slotCount());
    context.setStat("brickSlotsAllocated", pool.allocatedSlots());
    context.setStat("brickEvictions", static_cast<double>(pool.evictions()));
    // A frame still missing bricks is refined like a progressive one.
    context.setStat("samples", 1);
    context.setStat("converged", report.complete() && atTarget ? 1.0 : 0.0);
}

}  // namespace

int footprintLevel(const Scene& scene, const BrickedVolume& volume) {
    const Camera& camera = scene.camera;
    const float pixels = static_cast<float>(std::max(scene.viewport.y, 1));
    double pixelMm = camera.orthoHeight / pixels;
    if (camera.projection != Projection::Orthographic) {
        // The eye in the volume's frame, and the box point nearest to it.
        const glm::vec3 eye = glm::transpose(scene.volumeToWorld()) * camera.eye;
        const glm::vec3 half = scene.boxSize() * 0.5f;
        const float distance = glm::length(eye - glm::clamp(eye, -half, half));
        pixelMm = 2.0 * distance * std::tan(glm::radians(camera.fovYDegrees) * 0.5) / pixels;
    }
    const double ratio = pixelMm / minOf(volume.spacing());
    if (!(ratio > 1.0)) return 0;
    return std::clamp(static_cast<int>(std::floor(std::log2(ratio))), 0, volume.levelCount() - 1);
}

Status drawBrickedRaycast(RenderContext& context, FrameTarget& target, bool lit,
                          const PhongParameters& phong) {
    const Scene& scene = context.scene();
    const BrickedVolume& volume = *scene.bricked;
    std::vector<ShaderDefine> defines = {{"VOLUME_BRICKED", "1"}};
    if (lit) defines.push_back({"SHADING_PHONG", "1"});
    // Phong's six gradient taps a voxel from p stay in p's slot (bricked_volume.glsl).
    if (lit && volume.geometry().apron >= 2) defines.push_back({"BRICK_GRADIENT_IN_SLOT", "1"});
    if (scene.settings.countRaySamples) defines.push_back({"RAYCAST_COUNT_SAMPLES", "1"});
    const BandScissor band(scene.rows, target);
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "raycast.frag"}}, defines);
    if (!program) return program.error();
    const GlProgram& p = **program;
    std::string poolKey;
    auto pool = brickPool(context, poolKey);
    if (!pool) return pool.error();
    BrickPool& bricks = **pool;

    // The step follows the level (half a voxel of it at the default), and
    // the TF's opacity correction is relative to a voxel of level 0, so a
    // level changes the sampling, never the medium's opacity per mm.
    const int wanted = std::max(scene.settings.minBrickLevel, footprintLevel(scene, volume));
    std::string tfKey;
    const double level0Mm = minOf(volume.spacing());
    // Classify under the current TF first: which level fits depends on it.
    auto table = tfTable(context, context.stepRatio(), tfKey);
    if (Status s = bricks.prepareFrame(table->table(), tfKey); !s) return s;
    const int goal = bricks.fittingLevel(wanted);
    const int level = bricks.drawLevel(goal);
    const double stepMm = scene.settings.stepVoxels * minOf(volume.levelSpacing(level));
    if (level != 0) table = tfTable(context, stepMm / level0Mm, tfKey);

    setRayUniforms(p, context, target);
    noteInterleavedJitter(context);
    noteStillRefinable(context);
    p.set("uStep", static_cast<float>(stepMm));
    p.set("uMaxSamples",
          static_cast<int>(raySampleBound(glm::length(glm::dvec3(scene.boxSize())), stepMm)));
    p.set("uValueScale", bricks.valueScale());
    p.set("uValueBias", bricks.valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uTermination",
          scene.settings.earlyTermination ? scene.settings.terminationOpacity : 2.0f);
    glBindTextureUnit(BINDING_TRANSFER_FUNCTION, table->texture().id());
    const glm::vec3 dims = levelScale(volume.geometry(), level);
    const glm::ivec3 grid = volume.geometry().levels[static_cast<std::size_t>(level)].bricks;
    p.set("uSkipEmpty", scene.settings.emptySpaceSkipping ? 1 : 0);
    p.set("uBrickScale", dims / static_cast<float>(volume.geometry().interior()));
    p.set("uBrickGrid", grid);
    if (lit) {
        setPhongUniforms(p, scene, phong);
        p.set("uBrickVoxel", 1.0f / dims);
        p.set("uGradientScale", 0.5f * bricks.valueScale());
    }
    bricks.bind(p, level);

    GlBuffer counters;
    if (scene.settings.countRaySamples) counters = bindRayCounters();

    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    const int passes = std::clamp(phong.passes, 1, 64) * scene.settings.passFactor;
    const Status drawn =
        drawPasses(context, target, passes, [&](int k, const std::function<void()>& output) {
            p.use();
            p.set("uPassOffset", scene.settings.passStart(k, passes));
            output();
            context.drawFullscreenTriangle();
        });
    glUseProgram(0);
    const BrickFrameReport report = bricks.finishFrame();
    bricks.unbind();
    context.noteUse(poolKey, bricks.memoryBytes());
    if (!drawn) return drawn;
    context.setStat("raycastPasses", passes);
    if (counters) readRayCounters(context, counters);
    setStats(context, bricks, level, report, level == goal);
    return {};
}

}  // namespace obscura
