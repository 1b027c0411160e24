#pragma once
// Min/max of f per brick of voxels (with an apron so samples near a brick
// face are covered), TF-independent; and per TF the occupancy grid derived
// from it for empty-space skipping.
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/render/TransferFunction.h"
#include "obscura/volume/Volume.h"

namespace obscura {

inline constexpr int BRICK_SIZE = 8;
// Voxels beyond each brick face in its min/max: a sample inside the brick
// reads voxels up to one away (trilinear) or two (cubic B-spline,
// shaders/common_bspline.glsl). A wider apron only marks more bricks
// occupied, whose samples still contribute nothing: the images are the same.
inline constexpr int BRICK_APRON = 2;

class BrickGrid : public GpuStructure {
  public:
    static std::shared_ptr<BrickGrid> build(const Volume& volume);

    glm::ivec3 gridDims() const { return mGridDims; }
    const std::vector<glm::vec2>& minMax() const { return mMinMax; }  // f in [0,1]
    // Lives in host memory; counted for the budget all the same.
    std::size_t memoryBytes() const override { return mMinMax.size() * sizeof(glm::vec2); }

  private:
    glm::ivec3 mGridDims{0};
    std::vector<glm::vec2> mMinMax;
};

// R8UI texture over the brick grid: 0 for a brick that may contribute under
// the TF, otherwise the Chebyshev distance (in bricks, capped at 255) to the
// nearest such brick, so a ray can leap over a whole cube of empty bricks.
class OccupancyGrid : public GpuStructure {
  public:
    // `opacityTable` is the baked TF (any step): a brick is empty when every
    // table entry its value range touches has zero opacity.
    static std::shared_ptr<OccupancyGrid> build(const BrickGrid& bricks,
                                                const std::vector<glm::vec4>& opacityTable);

    const GlTexture& texture() const { return mTexture; }
    glm::ivec3 gridDims() const { return mGridDims; }
    double emptyFraction() const { return mEmptyFraction; }
    const std::vector<std::uint8_t>& distances() const { return mDistances; }
    std::size_t memoryBytes() const override { return mDistances.size(); }

  private:
    GlTexture mTexture;
    glm::ivec3 mGridDims{0};
    std::vector<std::uint8_t> mDistances;
    double mEmptyFraction = 0.0;
};

// Chessboard distance transform of `occupied` (exact, two chamfer passes
// over the 26-neighbourhood); exposed for tests.
std::vector<std::uint8_t> chebyshevDistance(const std::vector<bool>& occupied, glm::ivec3 dims);

}  // namespace obscura
