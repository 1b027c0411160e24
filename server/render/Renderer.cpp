#include "obscura/render/Renderer.h"

#include <chrono>
#include <cstring>

#include "obscura/gpu/GlAllocation.h"
#include "obscura/gpu/GpuTimer.h"
#include "obscura/gpu/PixelReadback.h"
#include "obscura/gpu/SoftwareRasteriser.h"
#include "obscura/render/BrickedVolume.h"
#include "obscura/render/FrameTarget.h"
#include "obscura/render/MeshSource.h"
#include "render/overlay/PlaneOutlinePass.h"

namespace obscura {

Renderer::Renderer(std::size_t cacheBudgetBytes, RenderLimits limits)
    : mMethods(createBuiltinMethods()),
      mCache(cacheBudgetBytes),
      mLimits(limits),
      mTarget(std::make_unique<FrameTarget>()),
      mReadback(std::make_unique<PixelReadback>()) {
    mSoftwareRasteriser = currentContextIsSoftwareRasteriser();
}

Renderer::~Renderer() = default;

const RenderMethod* Renderer::findMethod(std::string_view name) const {
    for (const auto& m : mMethods)
        if (m->name() == name) return m.get();
    return nullptr;
}

void Renderer::forget(std::uint64_t requester) {
    for (auto& m : mMethods) m->forget(requester);
}

void Renderer::depart(std::uint64_t requester) {
    for (auto& m : mMethods) m->depart(requester);
}

Result<ParameterValues> Renderer::validate(const Scene& scene) const {
    if (!scene.volume || scene.volume->voxelCount() == 0)
        return makeError("Renderer::render(): the scene has no volume");
    if (scene.viewport.x < 1 || scene.viewport.y < 1 || scene.viewport.x > mLimits.maxViewport ||
        scene.viewport.y > mLimits.maxViewport)
        return makeError("Renderer::render(): viewport " + std::to_string(scene.viewport.x) + "x" +
                         std::to_string(scene.viewport.y) + " outside 1.." +
                         std::to_string(mLimits.maxViewport));
    if (Status s = scene.camera.validate(); !s) return s.error();
    if (Status s = scene.light.validate(); !s) return s.error();
    if (Status s = scene.settings.validate(); !s) return s.error();
    if (scene.transferFunction.points().empty())
        return makeError("Renderer::render(): the transfer function has no points");
    const RenderMethod* method = findMethod(scene.method);
    if (method == nullptr) {
        std::string names;
        for (const auto& m : mMethods)
            names += (names.empty() ? "" : ", ") + std::string(m->name());
        return makeError("Renderer::render(): unknown method '" + scene.method + "' (" + names +
                         ")");
    }
    if (!scene.rows.whole()) {
        if (scene.rows.begin < 0 || scene.rows.end > scene.viewport.y)
            return makeError("Renderer::render(): rows " + std::to_string(scene.rows.begin) + ".." +
                             std::to_string(scene.rows.end) + " outside the viewport's " +
                             std::to_string(scene.viewport.y));
        if (!method->supportsTiles())
            return makeError("Renderer::render(): method '" + scene.method +
                             "' cannot draw a band of rows on its own");
    }
    if (!scene.sweep.whole()) {
        const SweepRange& r = scene.sweep;
        if (r.first < 0 || r.bands < 1 || r.bands > 1024 || r.bands > scene.viewport.y ||
            !scene.rows.whole())
            return makeError("Renderer::render(): a sweep range from step " +
                             std::to_string(r.first) + " in " + std::to_string(r.bands) +
                             " bands (negative, too many bands, or with a band of rows)");
        if (!method->supportsSweeps())
            return makeError("Renderer::render(): method '" + scene.method +
                             "' cannot draw a range of a sweep");
    }
    if (!scene.meshes.empty()) {
        if (Status s = validateSceneMeshes(scene.meshes); !s)
            return makeError("Renderer::render(): " + s.message());
        if (!method->drawsMeshes())
            return makeError("Renderer::render(): method '" + scene.method +
                             "' does not draw meshes (vao, vct, phong and emission-absorption do)");
    }
    if (Status s = validatePlaneOutlines(scene.planeOutlines); !s)
        return makeError("Renderer::render(): " + s.message());
    ParameterValues values = ParameterValues::defaults(method->parameters());
    for (const auto& [name, value] : scene.parameters.all()) {
        if (Status s = values.set(method->parameters(), name, value); !s)
            return makeError("Renderer::render(): " + scene.method + ": " + s.message());
    }
    return values;
}

Result<Frame> Renderer::render(const Scene& input, std::uint64_t requester) {
    const auto wallStart = std::chrono::steady_clock::now();
    auto parameters = validate(input);
    if (!parameters) return parameters.error();
    Scene scene = input;
    scene.parameters = std::move(*parameters);
    RenderMethod* method = nullptr;
    for (auto& m : mMethods)
        if (m->name() == scene.method) method = m.get();

    // Structures of volumes every session has closed go first: they would
    // only be evicted under the budget otherwise.
    mCache.releaseClosedVolumes();
    mCache.noteVolume(scene.volumeId, scene.volume);

    if (Status s = mTarget->resize(scene.viewport.x, scene.viewport.y); !s) return s.error();
    RenderContext context(scene, mCache, mPrograms);
    context.setBackgroundServices(mServices.get(), requester);
    GpuTimer timer;
    const auto renderStart = std::chrono::steady_clock::now();
    clearGlErrors();
    timer.begin();
    Status status = method->render(context, *mTarget);
    // Overlays go over whatever the method drew (docs/mpr.md section 10).
    const bool unfinished = context.sweepUnfinished();
    if (status && !unfinished && !context.imageSkipped() && !scene.planeOutlines.empty())
        status = drawPlaneOutlines(context, *mTarget);
    timer.end();
    // The readback below waits for the frame anyway, so waiting here costs
    // nothing and gives the CPU-side span of the GL work. Bounded: a GPU
    // that does not finish fails this frame instead of the render thread.
    if (!GlFence::insert().wait(timeoutNs(mLimits.frameTimeout)))
        return makeError("Renderer::render(): the GPU did not finish the frame within " +
                         std::to_string(mLimits.frameTimeout.count()) + " ms");
    const double finishedMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - renderStart)
            .count();
    if (!status) return status.error();
    // Any allocation of the frame that ran out of GPU memory (structures and
    // scratch buffers without their own check) fails the frame, and the
    // structures it used are dropped so the next frame builds them afresh
    // rather than drawing from a texture without storage.
    if (glRanOutOfMemory()) {
        for (const StructureUse& use : context.used()) mCache.erase(use.key);
        return makeError("Renderer::render(): out of GPU memory for the frame's resources");
    }

    Frame frame;
    frame.width = scene.viewport.x;
    // llvmpipe stamps timer queries when its deferred command queue is
    // flushed, not when rasterisation runs, so its query results are
    // meaningless; there the GL work runs on the CPU and its span is the
    // GPU time.
    frame.gpuMs = mSoftwareRasteriser ? finishedMs : timer.elapsedMs();
    frame.structures = context.used();
    frame.structureBytes = context.usedBytes();
    frame.stats = context.stats();
    // A range of a sweep with slices left: its targets are kept, nothing read.
    if (unfinished) {
        frame.wallMs =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart)
                .count();
        return frame;
    }

    // Only the band drawn is read back (GL rows count from the bottom).
    const int rowBegin = scene.rows.whole() ? 0 : scene.rows.begin;
    const int rowEnd = scene.rows.whole() ? scene.viewport.y : scene.rows.end;
    std::vector<std::uint8_t> bottomUp;
    if (!context.imageSkipped()) {
        if (Status s = mReadback->start(mTarget->color(), scene.viewport.x, rowEnd - rowBegin,
                                        scene.viewport.y - rowEnd);
            !s)
            return s.error();
        auto read = mReadback->finish(mLimits.frameTimeout);
        if (!read) return read.error();
        bottomUp = std::move(*read);
    }

    frame.height = rowEnd - rowBegin;
    frame.rowBegin = rowBegin;
    // A bricked volume drawn by a method that needs it whole: which pyramid
    // level its proxy (scene.volume) is.
    if (scene.bricked && frame.stats.count("brickLevel") == 0)
        frame.stats["proxyLevel"] = scene.bricked->proxyLevel();
    frame.standardError = context.standardError();
    frame.pendingTask = context.pendingTask();
    // GL rows start at the bottom; images and the wire start at the top.
    const std::size_t rowBytes = static_cast<std::size_t>(frame.width) * 4;
    frame.rgba.resize(bottomUp.size());
    for (int y = 0; !bottomUp.empty() && y < frame.height; ++y)
        std::memcpy(frame.rgba.data() + static_cast<std::size_t>(y) * rowBytes,
                    bottomUp.data() + static_cast<std::size_t>(frame.height - 1 - y) * rowBytes,
                    rowBytes);
    frame.wallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wallStart)
            .count();
    return frame;
}

}  // namespace obscura
