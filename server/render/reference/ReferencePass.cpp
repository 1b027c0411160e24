#include "render/reference/ReferencePass.h"

#include <algorithm>
#include <cstring>

#include "obscura/render/SampleCount.h"
#include "obscura/render/StructureKey.h"
#include "render/BrickGrid.h"
#include "render/RaycastPass.h"
#include "render/Reconstruction.h"
#include "render/ShaderBindings.h"
#include "render/TransferFunctionTexture.h"
#include "render/VolumeTexture.h"
#include "render/reference/ExtinctionTable.h"

namespace obscura {
namespace {

class KeyHasher {
  public:
    template <typename T>
    void add(const T& value) {
        unsigned char bytes[sizeof(T)];
        std::memcpy(bytes, &value, sizeof(T));
        for (unsigned char b : bytes) {
            mHash ^= b;
            mHash *= 1099511628211ull;
        }
    }
    void add(std::string_view text) {
        for (char c : text) add(c);
        add('\0');
    }
    std::uint64_t value() const { return mHash; }

  private:
    std::uint64_t mHash = 1469598103934665603ull;  // FNV-1a
};

const StructureDeclaration& extinctionDeclaration() {
    static const StructureDeclaration d{"extinction table", INVALIDATED_BY_TRANSFER_FUNCTION,
                                        "16 KiB"};
    return d;
}

std::shared_ptr<ExtinctionTable> extinctionTable(RenderContext& context) {
    const TransferFunction& tf = context.scene().transferFunction;
    const std::string key =
        StructureKey(context.scene(), "extinction", extinctionDeclaration()).str();
    auto result = context.cache().getOrBuild<ExtinctionTable>(
        key,
        [&]() -> Result<std::shared_ptr<ExtinctionTable>> { return ExtinctionTable::build(tf); });
    context.noteUse(key, (*result)->memoryBytes());
    return *result;
}

// Every pixel's mean so far (the method's pass then draws its band over
// it); pixels from `unsampledFrom` on (that row from its column, the rows
// above whole) show nothing yet.
Status drawMean(RenderContext& context, const ProgressiveAccumulator& accumulator,
                glm::ivec2 unsampledFrom) {
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, "reference_display.frag"}});
    if (!program) return program.error();
    glProgramUniform2i((*program)->id(), (*program)->uniform("uUnsampledFrom"), unsampledFrom.x,
                       unsampledFrom.y);
    (*program)->use();
    glBindTextureUnit(BINDING_REFERENCE_MEAN, accumulator.mean().id());
    context.drawFullscreenTriangle();
    glBindTextureUnit(BINDING_REFERENCE_MEAN, 0);
    // The method's pass then stores into the image this pass sampled.
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    return {};
}

}  // namespace

ReferencePassSetup referencePassSetup(std::string_view method, std::string_view fragmentShader,
                                      const ParameterValues& parameters) {
    ReferencePassSetup setup;
    setup.method = method;
    setup.fragmentShader = fragmentShader;
    setup.samplesPerBatch = static_cast<int>(parameters.number("samplesPerFrame"));
    setup.targetSamples = static_cast<std::uint64_t>(parameters.number(SAMPLE_TARGET_PARAMETER));
    setup.stepsPerFrame = static_cast<std::uint64_t>(parameters.number(STEPS_PER_FRAME_PARAMETER));
    return setup;
}

const StructureDeclaration& accumulationDeclaration(bool dependsOnLight) {
    auto make = [](unsigned light) {
        return StructureDeclaration{
            "accumulation (mean, M2)",
            INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION | light |
                INVALIDATED_BY_CAMERA | INVALIDATED_BY_VIEWPORT | INVALIDATED_BY_PARAMETERS |
                INVALIDATED_BY_STEP,
            "32 B/pixel (two RGBA32F images); the last 4 accumulations are kept"};
    };
    static const StructureDeclaration lit = make(INVALIDATED_BY_LIGHT);
    static const StructureDeclaration unlit = make(0u);
    return dependsOnLight ? lit : unlit;
}

std::vector<StructureDeclaration> referenceStructures(bool dependsOnLight) {
    std::vector<StructureDeclaration> list = raycastStructures(RaycastShading::None);
    list.push_back(extinctionDeclaration());
    list.push_back(accumulationDeclaration(dependsOnLight));
    return list;
}

std::string referenceAccumulationKey(const Scene& scene, const ReferencePassSetup& setup) {
    // The render settings no flag covers (the step is its own segment).
    KeyHasher settings;
    const RenderSettings& s = scene.settings;
    settings.add(s.jitter);
    settings.add(s.emptySpaceSkipping);
    settings.add(s.earlyTermination);
    settings.add(s.terminationOpacity);
    settings.add(s.clipMin);
    settings.add(s.clipMax);
    settings.add(s.clipPlane);
    settings.add(s.background);
    KeyHasher parameters;
    for (const auto& [name, value] : scene.parameters.all()) {
        if (name == SAMPLE_TARGET_PARAMETER || name == STEPS_PER_FRAME_PARAMETER) continue;
        parameters.add(std::string_view(name));
        for (double v : value) parameters.add(v);
    }
    return StructureKey(scene, "reference", accumulationDeclaration(setup.dependsOnLight))
        .with("method", setup.method)
        .withHex("parameters", parameters.value())
        .withHex("settings", settings.value())
        .str();
}

Status ReferencePass::draw(RenderContext& context, FrameTarget& target,
                           const ReferencePassSetup& setup,
                           const std::function<void(const GlProgram&)>& setUniforms) {
    const Scene& scene = context.scene();
    const std::vector<ShaderDefine> defines =
        reconstructionDefines(reconstructionOf(scene.parameters), *scene.volume);
    auto program = context.programs().get(
        {{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, setup.fragmentShader}},
        defines);
    if (!program) return program.error();
    const GlProgram& p = **program;

    // Acquire (and possibly build) every structure before binding anything.
    auto scalar = context.volumeTexture();
    if (!scalar) return scalar.error();
    const auto tf = context.transferFunctionTexture();
    const auto extinction = extinctionTable(context);
    std::shared_ptr<OccupancyGrid> occupancy;
    if (scene.settings.emptySpaceSkipping) occupancy = context.occupancyGrid();

    const std::string key = referenceAccumulationKey(scene, setup);
    auto accumulator =
        std::dynamic_pointer_cast<ProgressiveAccumulator>(context.cache().lookup(key));
    if (!accumulator || accumulator->width() != target.width() ||
        accumulator->height() != target.height()) {
        accumulator = recycle(context, target.width(), target.height());
        if (accumulator)
            accumulator->restart(setup.samplesPerBatch);
        else
            accumulator = ProgressiveAccumulator::create(target.width(), target.height(),
                                                         setup.samplesPerBatch);
        context.cache().insert(key, accumulator);
    }
    std::erase(mRecentKeys, key);
    mRecentKeys.push_back(key);
    while (mRecentKeys.size() > MAX_KEPT) {
        context.cache().erase(mRecentKeys.front());
        mRecentKeys.pop_front();
    }
    context.noteUse(key, accumulator->memoryBytes());
    const bool accumulate = accumulator->samples() < setup.targetSamples;

    setRayUniforms(p, context, target);
    const glm::dvec3 spacing = scene.volume->spacing;
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    p.set("uValueScale", (*scalar)->valueScale());
    p.set("uValueBias", (*scalar)->valueBias());
    p.set("uTfSize", static_cast<float>(TF_TABLE_SIZE));
    p.set("uTermination",
          scene.settings.earlyTermination ? scene.settings.terminationOpacity : 2.0f);
    p.set("uRefStep", static_cast<float>(minSpacing));
    p.set("uDims", glm::vec3(scene.volume->dims));
    p.set("uSpacing", glm::vec3(spacing));
    p.set("uAccumulate", accumulate ? 1 : 0);
    // Steps per pixel by the estimate; a frame draws as many pixels as its
    // steps allow (stepsPerFrame, which the render service fits to its slice
    // budget), so a batch takes about `bands` frames.
    const std::uint64_t stepsPerPixel = static_cast<std::uint64_t>(setup.samplesPerBatch) *
                                        std::max<std::uint64_t>(setup.stepsPerRay, 1);
    const std::uint64_t pixels =
        static_cast<std::uint64_t>(target.width()) * static_cast<std::uint64_t>(target.height());
    const std::uint64_t pixelsPerFrame =
        std::max<std::uint64_t>(std::max<std::uint64_t>(setup.stepsPerFrame, 1) / stepsPerPixel, 1);
    const auto bands = static_cast<double>((pixels + pixelsPerFrame - 1) / pixelsPerFrame);
    const ProgressiveAccumulator::Band band =
        accumulate ? accumulator->nextBand(static_cast<std::int64_t>(pixelsPerFrame))
                   : ProgressiveAccumulator::Band{0, 0};
    p.set("uBandRows", glm::vec2(band.rowBegin, band.rowEnd));
    p.set("uBandColumns", glm::vec2(band.colBegin, band.colEnd));
    p.set("uSamplesPerBatch", setup.samplesPerBatch);
    p.set("uMaxSecondarySamples", static_cast<int>(MAX_RAY_SAMPLES));
    glProgramUniform1ui(p.id(), p.uniform("uBatch"), accumulator->batches());
    KeyHasher stream;  // stable across runs and platforms, unlike std::hash
    stream.add(setup.method);
    glProgramUniform1ui(p.id(), p.uniform("uSeed"), static_cast<GLuint>(stream.value()));
    if (occupancy) {
        glBindTextureUnit(BINDING_OCCUPANCY, occupancy->texture().id());
        p.set("uSkipEmpty", 1);
        p.set("uBrickScale", glm::vec3(scene.volume->dims) / static_cast<float>(BRICK_SIZE));
        p.set("uBrickGrid", occupancy->gridDims());
    } else {
        p.set("uSkipEmpty", 0);
    }
    setUniforms(p);

    glBindTextureUnit(BINDING_VOLUME, (*scalar)->texture().id());
    glBindTextureUnit(BINDING_TRANSFER_FUNCTION, tf->texture().id());
    glBindTextureUnit(BINDING_EXTINCTION, extinction->texture().id());
    glBindImageTexture(IMAGE_ACCUM_MEAN, accumulator->mean().id(), 0, GL_FALSE, 0, GL_READ_WRITE,
                       GL_RGBA32F);
    glBindImageTexture(IMAGE_ACCUM_M2, accumulator->m2().id(), 0, GL_FALSE, 0, GL_READ_WRITE,
                       GL_RGBA32F);

    target.bind();
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    // Pixels of the first batch not drawn yet have no sample to show.
    const glm::ivec2 unsampled = accumulator->batches() == 0 && accumulate
                                     ? glm::ivec2(band.colBegin, band.rowBegin)
                                     : glm::ivec2(0, target.height());
    // A band in the middle of a batch is not shown when the scene says so:
    // no image to draw or read back.
    const bool endsBatch = band.rowEnd == target.height() && band.colEnd == target.width();
    const bool shown = !scene.imageOnBatchEnd || !accumulate || endsBatch;
    if (!shown)
        context.skipImage();
    else if (Status st = drawMean(context, *accumulator, unsampled); !st)
        return st;
    if (accumulate) {
        glEnable(GL_SCISSOR_TEST);
        glScissor(band.colBegin, band.rowBegin, band.colEnd - band.colBegin,
                  band.rowEnd - band.rowBegin);
        p.use();
        context.drawFullscreenTriangle();
        glDisable(GL_SCISSOR_TEST);
    }
    glUseProgram(0);
    // The next batch, the next frame's display and the readbacks see this
    // batch's image stores.
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT |
                    GL_TEXTURE_FETCH_BARRIER_BIT);
    glBindImageTexture(IMAGE_ACCUM_MEAN, 0, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
    glBindImageTexture(IMAGE_ACCUM_M2, 0, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RGBA32F);
    glBindTextureUnit(BINDING_EXTINCTION, 0);

    if (accumulate) accumulator->finishBand();
    context.setStat("samples", static_cast<double>(accumulator->samples()));
    context.setStat("batches", accumulator->batches());
    context.setStat("bands", bands);
    // The steps this band took by the estimate above: the render service
    // learns their cost and sizes the next bands to its slice budget.
    context.setStat("bandSteps", static_cast<double>(stepsPerPixel) * band.pixels());
    context.setStat("batchComplete", !accumulate || accumulator->batchComplete() ? 1.0 : 0.0);
    context.setStat("converged", accumulator->samples() >= setup.targetSamples ? 1.0 : 0.0);
    if (accumulator->batches() >= 2) {
        const ConvergenceEstimate e = accumulator->convergence();
        context.setStat("standard_error", e.meanStandardError);
        context.setStat("standard_error_max", e.maxStandardError);
        context.setStandardError(e.pixelStandardError);
    }
    return {};
}

std::shared_ptr<ProgressiveAccumulator> ReferencePass::recycle(RenderContext& context, int width,
                                                               int height) {
    if (mRecentKeys.size() < MAX_KEPT) return nullptr;
    auto oldest = std::dynamic_pointer_cast<ProgressiveAccumulator>(
        context.cache().lookup(mRecentKeys.front()));
    context.cache().erase(mRecentKeys.front());
    mRecentKeys.pop_front();
    if (!oldest || oldest->width() != width || oldest->height() != height) return nullptr;
    return oldest;
}

}  // namespace obscura
