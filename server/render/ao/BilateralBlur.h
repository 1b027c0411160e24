#pragma once
// Depth-aware blur of an AO buffer (shaders/bilateral_blur.comp): Gaussian
// over (2r+1)^2 pixels (sigma = r/2) times a Gaussian of the first-hit
// depth difference (sigma = depthSigma mm); pixels without a hit are left
// alone and not gathered. radius 0 copies.
#include "obscura/gpu/GlObjects.h"
#include "obscura/render/RenderContext.h"

namespace obscura {

// Writes GL rows [firstRow, firstRow + rowCount) of `output` (rowCount 0:
// all), reading `radius` rows beyond them, so a band of the frame (Scene::rows)
// needs its input only that far past the band.
Status bilateralBlur(ProgramCache& programs, const GlTexture& input, const GlTexture& output,
                     int width, int height, int radius, float depthSigma, int firstRow = 0,
                     int rowCount = 0);

}  // namespace obscura
