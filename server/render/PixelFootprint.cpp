#include "render/PixelFootprint.h"

#include <algorithm>
#include <cmath>

namespace obscura {

float pixelFootprintMm(const Camera& camera, glm::ivec2 viewport) {
    const float rows = static_cast<float>(std::max(viewport.y, 1));
    if (camera.projection == Projection::Orthographic) return camera.orthoHeight / rows;
    const float depth = std::max(glm::dot(-camera.eye, camera.forward()), 1e-3f);
    const float halfAngle = glm::radians(camera.fovYDegrees) * 0.5f;
    return 2.0f * depth * std::tan(halfAngle) / rows;
}

}  // namespace obscura
