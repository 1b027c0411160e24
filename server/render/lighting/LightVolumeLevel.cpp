#include "render/lighting/LightVolumeLevel.h"

#include <algorithm>
#include <cmath>

#include "render/lighting/IlluminationVolume.h"

namespace obscura {

float imageLevelResolution(glm::ivec3 volumeDims, glm::vec3 boxSize, glm::dvec3 spacing,
                           bool isotropicCells, float pixelMm) {
    constexpr float COARSEST = 0.125f;
    const float smallest = static_cast<float>(std::min({spacing.x, spacing.y, spacing.z}));
    // Cells of smallest / level mm: at least a pixel where level <= smallest / pixel.
    const float limit = pixelMm > 0.0f && std::isfinite(pixelMm) ? smallest / pixelMm : 1.0f;
    float level = 1.0f;
    while (level > COARSEST && level > limit) level *= 0.5f;
    auto cells = [&](float r) {
        const glm::dvec3 d(illuminationDims(volumeDims, boxSize, r, isotropicCells));
        return d.x * d.y * d.z;
    };
    while (level > COARSEST && cells(level) > MAX_IMAGE_LEVEL_CELLS) level *= 0.5f;
    return level;
}

}  // namespace obscura
