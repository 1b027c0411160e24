#include "render/ao/OpacityVolumeLevel.h"

#include <cmath>

namespace obscura {

double opacityVolumeBytes(glm::ivec3 volumeDims, int factor, bool mipmapped) {
    const glm::dvec3 texels = glm::ceil(glm::dvec3(volumeDims) / static_cast<double>(factor));
    return texels.x * texels.y * texels.z * 2.0 * (mipmapped ? 8.0 / 7.0 : 1.0);
}

int opacityVolumeFactor(glm::ivec3 volumeDims, std::size_t budgetBytes, bool mipmapped) {
    constexpr int COARSEST = 4;
    const double share = OPACITY_VOLUME_BUDGET_SHARE * static_cast<double>(budgetBytes);
    int factor = 1;
    while (factor < COARSEST && opacityVolumeBytes(volumeDims, factor, mipmapped) > share)
        factor *= 2;
    return factor;
}

}  // namespace obscura
