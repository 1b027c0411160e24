#pragma once
// VOM's per-frame structures (diaz2010 section 4.3): the colour of the ray
// cast, its depth map as a 2D summed-area table of (closeness, count) in
// one RG32UI texture (the paper's SAT_depth and SAT_N packed, so one fetch
// serves both), and the full-ray first-hit closeness for structure
// selection. Rebuilt every frame on the GPU, no CPU round trip.
#include <memory>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/FrameTarget.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureCache.h"
#include "render/sat/ScanSchedule.h"

namespace obscura {

class ScreenSat : public GpuStructure {
  public:
    static Result<std::shared_ptr<ScreenSat>> create(int width, int height);

    // Scans the depth/count image written by the ray cast into its SAT.
    // Scans GL rows [firstRow, firstRow + rowCount) (rowCount 0: all), the
    // row below them zeroed: box sums within them are exact, as over the
    // whole image (a band of the frame, Scene::rows).
    Status build(ProgramCache& programs, ScanSchedule schedule = ScanSchedule::Auto,
                 int firstRow = 0, int rowCount = 0);

    FrameTarget& color() { return mColor; }
    const GlTexture& sat() const { return mSat; }            // RG32UI
    const GlTexture& rayDepth() const { return mRayDepth; }  // R32UI closeness
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    FrameTarget mColor;
    GlTexture mSat;
    GlTexture mRayDepth;
    int mWidth = 0;
    int mHeight = 0;
    std::size_t mBytes = 0;
};

}  // namespace obscura
