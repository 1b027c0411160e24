#pragma once
// Where brick `index` of a pyramid's index lies: its level and its brick
// coordinates within the level (the inverse of PyramidGeometry::brickIndex).
#include <cstdint>

#include <glm/glm.hpp>

#include "obscura/bricks/PyramidFormat.h"

namespace obscura {

struct BrickAddress {
    int level = 0;
    glm::ivec3 brick{0};
};

// `index` must be below geometry.brickCount().
BrickAddress brickAddress(const PyramidGeometry& geometry, std::uint64_t index);

}  // namespace obscura
