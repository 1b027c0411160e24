#include "obscura/render/Light.h"

#include <cmath>

namespace obscura {

Status Light::validate() const {
    auto finite = [](const glm::vec3& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    if (!finite(direction) || !finite(position) || !finite(color) || !std::isfinite(intensity))
        return makeError("Light: values must be finite");
    if (type == LightType::Directional && glm::length(direction) < 1e-6f)
        return makeError("Light: directional light needs a non-zero direction");
    if (intensity < 0.0f || intensity > 100.0f)
        return makeError("Light: intensity must be in [0, 100]");
    if (color.r < 0.0f || color.g < 0.0f || color.b < 0.0f)
        return makeError("Light: colour must be non-negative");
    return {};
}

}  // namespace obscura
