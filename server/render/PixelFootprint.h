#pragma once
// The width of one pixel where the volume is: the scale that structures
// built "no finer than the image can show" (issue 17) are sized against
// (lightvol's level, vao/vct's opacity volume).
#include <glm/glm.hpp>

#include "obscura/render/Scene.h"

namespace obscura {

// Width in mm of one pixel at the volume's centre (the world origin): the
// view's height over the viewport's rows, at the centre's depth for a
// perspective camera.
float pixelFootprintMm(const Camera& camera, glm::ivec2 viewport);

}  // namespace obscura
