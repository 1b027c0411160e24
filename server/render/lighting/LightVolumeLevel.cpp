#include "render/lighting/LightVolumeLevel.h"

#include <algorithm>
#include <cmath>

#include "render/lighting/IlluminationVolume.h"

namespace obscura {

double imageLevelCellCap(std::size_t budgetBytes, double bytesPerCell) {
    const double share = IMAGE_LEVEL_BUDGET_SHARE * static_cast<double>(budgetBytes);
    return std::min(MAX_IMAGE_LEVEL_CELLS, share / std::max(bytesPerCell, 1.0));
}

float imageLevelResolution(glm::ivec3 volumeDims, glm::vec3 boxSize, glm::dvec3 spacing,
                           bool isotropicCells, float pixelMm, double maxCells) {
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
    while (level > COARSEST && cells(level) > maxCells) level *= 0.5f;
    return level;
}

}  // namespace obscura
