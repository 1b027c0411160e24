#include "render/BrickGrid.h"

#include <gtest/gtest.h>

namespace obscura {
namespace {

TEST(BrickGrid, ChebyshevDistanceIsExact) {
    const glm::ivec3 dims(9, 7, 5);
    std::vector<bool> occupied(static_cast<std::size_t>(dims.x * dims.y * dims.z), false);
    const glm::ivec3 seed(2, 3, 1);
    occupied[static_cast<std::size_t>((seed.z * dims.y + seed.y) * dims.x + seed.x)] = true;
    const auto dist = chebyshevDistance(occupied, dims);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const glm::ivec3 d = glm::abs(glm::ivec3(x, y, z) - seed);
                const int expected = std::max({d.x, d.y, d.z});
                EXPECT_EQ(dist[static_cast<std::size_t>((z * dims.y + y) * dims.x + x)], expected);
            }
}

TEST(BrickGrid, NothingOccupiedSaturates) {
    const auto dist = chebyshevDistance(std::vector<bool>(8, false), glm::ivec3(2));
    for (auto d : dist) EXPECT_EQ(d, 255);
}

TEST(BrickGrid, MinMaxIncludesTheApron) {
    Volume v(glm::ivec3(16, 8, 8), ScalarType::UInt8);
    v.setValue(8, 4, 4, 255.0);  // first voxel of brick x=1, inside the apron of brick 0
    v.setValue(0, 0, 0, 0.0);
    v.invalidateCache();
    const auto grid = BrickGrid::build(v);
    ASSERT_EQ(grid->gridDims(), glm::ivec3(2, 1, 1));
    EXPECT_FLOAT_EQ(grid->minMax()[0].y, 1.0f);  // brick 0 sees the apron voxel
    EXPECT_FLOAT_EQ(grid->minMax()[1].y, 1.0f);
    EXPECT_FLOAT_EQ(grid->minMax()[1].x, 0.0f);
}

// A cubic B-spline sample inside a brick reads voxels up to two beyond its
// faces (shaders/common_bspline.glsl): voxel 9 is the second voxel of brick
// 1, so brick 0 must see it (with the former one-voxel apron it did not).
TEST(BrickGrid, MinMaxCoversTheBsplineSupport) {
    Volume v(glm::ivec3(24, 8, 8), ScalarType::UInt8);
    v.setValue(9, 4, 4, 255.0);
    v.invalidateCache();
    const auto grid = BrickGrid::build(v);
    ASSERT_EQ(grid->gridDims(), glm::ivec3(3, 1, 1));
    EXPECT_FLOAT_EQ(grid->minMax()[0].y, 1.0f);
    EXPECT_FLOAT_EQ(grid->minMax()[1].y, 1.0f);
    EXPECT_FLOAT_EQ(grid->minMax()[2].y, 0.0f);  // voxel 9 is 7 voxels before brick 2
}

}  // namespace
}  // namespace obscura
