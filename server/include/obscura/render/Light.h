#pragma once
#include <glm/glm.hpp>

#include "obscura/util/Result.h"

namespace obscura {

enum class LightType { Headlight, Directional, Point };

struct Light {
    LightType type = LightType::Headlight;
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // directional: direction light travels (world)
    glm::vec3 position{0.0f};                // point light, world mm
    glm::vec3 color{1.0f};
    float intensity = 1.0f;

    Status validate() const;
};

}  // namespace obscura
