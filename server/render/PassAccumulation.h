#pragma once
// Several jittered passes of one frame averaged before the frame is
// quantised (docs/methods/baselines.md, "Jittered passes"): a float target
// the passes are added into with weight 1/passes, then copied into the
// method's RGBA8 frame. Averaging in 8 bits would add up to passes/2 codes
// of rounding. Per-viewport scratch, kept in the structure cache.
#include <functional>
#include <memory>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureCache.h"

namespace obscura {

class PassAccumulation : public GpuStructure {
  public:
    static Result<std::shared_ptr<PassAccumulation>> create(int width, int height);

    std::size_t memoryBytes() const override { return mBytes; }

    // Clears the float target and calls drawPass(k, output) for k = 0 ..
    // passes-1; drawPass binds its program and calls output() right before
    // drawing the pass's final image: output() binds the float target with
    // additive blending of weight 1/passes. Passes that draw intermediate
    // targets first disable blending for them. The mean is then written
    // into `target`.
    Status accumulate(RenderContext& context, FrameTarget& target, int passes,
                      const std::function<void(int, const std::function<void()>&)>& drawPass) const;

    // accumulate() in its steps, for a frame whose passes are drawn over
    // several turns (SliceMethod's kept sweeps): clear() before the first
    // pass, bindOutput() before each pass's final image, resolve() after the
    // last pass writes the mean into `target`.
    void clear() const;
    void bindOutput(int passes) const;
    Status resolve(RenderContext& context, FrameTarget& target) const;

  private:
    GlTexture mColor;
    GlFramebuffer mFramebuffer;
    int mWidth = 0;
    int mHeight = 0;
    std::size_t mBytes = 0;
};

// One pass: drawPass(0, output) with output() binding `target` (blending
// off); more: through the viewport's PassAccumulation.
Status drawPasses(RenderContext& context, FrameTarget& target, int passes,
                  const std::function<void(int, const std::function<void()>&)>& drawPass);

}  // namespace obscura
