#include "render/bricks/BrickAddress.h"

#include "obscura/util/Check.h"

namespace obscura {

BrickAddress brickAddress(const PyramidGeometry& geometry, std::uint64_t index) {
    OBSCURA_CHECK_LT(index, geometry.brickCount());
    int level = 0;
    while (level + 1 < static_cast<int>(geometry.levels.size()) &&
           geometry.levels[static_cast<std::size_t>(level) + 1].firstBrick <= index)
        ++level;
    const PyramidLevel& l = geometry.levels[static_cast<std::size_t>(level)];
    const std::uint64_t local = index - l.firstBrick;
    const auto nx = static_cast<std::uint64_t>(l.bricks.x);
    const auto ny = static_cast<std::uint64_t>(l.bricks.y);
    return {level, glm::ivec3(static_cast<int>(local % nx), static_cast<int>((local / nx) % ny),
                              static_cast<int>(local / (nx * ny)))};
}

}  // namespace obscura
