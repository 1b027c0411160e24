#pragma once
// Renders a Scene with the scene's method into pixels. GL thread only; the
// context must be current when it is created, used and destroyed.
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/render/RenderContext.h"
#include "obscura/render/RenderLimits.h"
#include "obscura/render/RenderMethod.h"
#include "obscura/render/Scene.h"
#include "obscura/render/StructureCache.h"

namespace obscura {

struct Frame {
    int width = 0;
    // rows in `rgba`: the band drawn (Scene::rows) or the viewport; 0 for a
    // range of a sweep that does not end it (Scene::sweep)
    int height = 0;
    int rowBegin = 0;                // the viewport row of rgba's first row
    std::vector<std::uint8_t> rgba;  // RGBA8, top row first; empty: Scene::imageOnBatchEnd
    double gpuMs = 0.0;              // GPU time of the method's passes (see Renderer.cpp)
    double wallMs = 0.0;             // CPU wall time of render + readback
    std::size_t structureBytes = 0;  // GPU memory of the structures this frame used
    std::vector<StructureUse> structures;
    std::map<std::string, double> stats;  // method-specific, see RenderContext::setStat
    // Progressive methods: the standard error of each pixel's mean per RGB
    // channel (linear, top row first), from the last completed batch count;
    // null before two batches and for other methods.
    std::shared_ptr<const std::vector<float>> standardError;
    // Set when the method waited on background preprocessing (and drew its
    // fallback): the task to report and to re-render once it is done.
    std::optional<PendingTask> pendingTask;
};

class FrameTarget;
class PixelReadback;

class Renderer {
  public:
    explicit Renderer(std::size_t cacheBudgetBytes = std::size_t{2} << 30,
                      RenderLimits limits = {});
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    // Validates the scene (viewport, camera, light, settings, method and its
    // parameters) and renders it. Missing parameters take their defaults.
    // `requester` is the session the frame is for: it is who waits for a
    // background job the frame starts or joins (BackgroundTaskSource).
    Result<Frame> render(const Scene& scene, std::uint64_t requester = 0);

    const RenderMethod* findMethod(std::string_view name) const;
    // What the methods keep for `requester` between frames (a sweep in
    // progress) is freed: its frame was dropped, or its session left.
    void forget(std::uint64_t requester);
    // Its session left: everything the methods keep for `requester` is freed.
    void depart(std::uint64_t requester);
    const std::vector<std::unique_ptr<RenderMethod>>& methods() const { return mMethods; }
    StructureCache& cache() { return mCache; }
    // llvmpipe, softpipe or SwiftShader: the GL work runs on the CPU.
    bool softwareRasteriser() const { return mSoftwareRasteriser; }
    // Where methods get their preprocessing (BackgroundServices::create;
    // shared, thread-safe); without them it is computed synchronously in
    // memory.
    void setBackgroundServices(std::shared_ptr<BackgroundServices> services) {
        mServices = std::move(services);
    }

    // Checks a scene without rendering; returns the parameters completed with
    // defaults on success.
    Result<ParameterValues> validate(const Scene& scene) const;

  private:
    std::vector<std::unique_ptr<RenderMethod>> mMethods;
    StructureCache mCache;
    ProgramCache mPrograms;
    RenderLimits mLimits;
    bool mSoftwareRasteriser = false;
    std::unique_ptr<FrameTarget> mTarget;
    std::unique_ptr<PixelReadback> mReadback;
    std::shared_ptr<BackgroundServices> mServices;
};

}  // namespace obscura
