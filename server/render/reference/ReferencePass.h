#pragma once
// The progressive pass shared by the reference renderers (docs/methods/evaluation.md): finds or
// starts the accumulation for the scene, binds the volume, TF, extinction table and accumulation
// images, adds one batch per frame until the sample target is reached, and reports convergence
// ("samples", "batches", "standard_error", "standard_error_max").
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/RenderMethod.h"
#include "render/reference/ProgressiveAccumulator.h"

namespace obscura {

struct ReferencePassSetup {
    std::string_view method;          // names the cache key and the random stream
    std::string_view fragmentShader;  // in shaders/, drawn over a fullscreen triangle
    bool dependsOnLight = false;      // whether the light keys the accumulation
    int samplesPerBatch = 1;          // K samples per pixel per frame
    std::uint64_t targetSamples = 1;  // accumulation stops once this many are in
    // Secondary-ray steps one frame may take, pixels x K x stepsPerRay (an
    // estimate); a costlier batch is split into bands of rows drawn on
    // successive frames.
    std::uint64_t stepsPerFrame = 8388608;
    std::uint64_t stepsPerRay = 1;
};

// Keyed (StructureKey) by the volume, TF, camera, viewport, step, render
// settings (except frameIndex, which seeds the baselines'
// jitter only), the light when `dependsOnLight`, and every parameter except
// "samples" (raising the target continues the accumulation) and
// "stepsPerFrame" (it only splits the work).
std::string referenceAccumulationKey(const Scene& scene, const ReferencePassSetup& setup);

// What a reference method builds: the ray caster's structures, the
// extinction table and the accumulation (keyed by the light when
// `dependsOnLight`), for the methods' structures() declarations.
std::vector<StructureDeclaration> referenceStructures(bool dependsOnLight);

// A setup with the batching every reference method shares filled in from its
// parameters: samplesPerFrame, samples and stepsPerFrame.
ReferencePassSetup referencePassSetup(std::string_view method, std::string_view fragmentShader,
                                      const ParameterValues& parameters);

// Parameters that never key the accumulation.
inline constexpr std::string_view SAMPLE_TARGET_PARAMETER = "samples";
inline constexpr std::string_view STEPS_PER_FRAME_PARAMETER = "stepsPerFrame";

class ReferencePass {
  public:
    Status draw(RenderContext& context, FrameTarget& target, const ReferencePassSetup& setup,
                const std::function<void(const GlProgram&)>& setUniforms);

  private:
    // The least recent accumulation's images when MAX_KEPT are kept and
    // they have the size wanted (its key dropped), for a new accumulation:
    // allocating two RGBA32F images of 2048² took half a second on llvmpipe,
    // once per camera move.
    std::shared_ptr<ProgressiveAccumulator> recycle(RenderContext& context, int width, int height);

    // Accumulations this method drew, most recently used last; beyond
    // MAX_KEPT the least recent is dropped from the cache, so a moving
    // camera does not fill the budget with stale images.
    static constexpr std::size_t MAX_KEPT = 4;
    std::deque<std::string> mRecentKeys;
};

}  // namespace obscura
