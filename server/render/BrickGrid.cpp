#include "render/BrickGrid.h"

#include <algorithm>

#include "obscura/util/ParallelRanges.h"

namespace obscura {
namespace {

template <typename T>
void brickRange(const Volume& volume, glm::ivec3 grid, int zBegin, int zEnd,
                std::vector<glm::vec2>& out) {
    const T* data = volume.dataAs<T>();
    const glm::ivec3 d = volume.dims;
    const ValueRange range = volume.valueRange();
    const double span = range.max > range.min ? range.max - range.min : 1.0;
    for (int bz = zBegin; bz < zEnd; ++bz)
        for (int by = 0; by < grid.y; ++by)
            for (int bx = 0; bx < grid.x; ++bx) {
                const glm::ivec3 b(bx, by, bz);
                const glm::ivec3 lo = glm::max(b * BRICK_SIZE - BRICK_APRON, glm::ivec3(0));
                const glm::ivec3 hi = glm::min((b + 1) * BRICK_SIZE + BRICK_APRON, d);  // exclusive
                T mn = data[0], mx = data[0];
                bool first = true;
                for (int z = lo.z; z < hi.z; ++z)
                    for (int y = lo.y; y < hi.y; ++y) {
                        const std::size_t row =
                            (static_cast<std::size_t>(z) * static_cast<std::size_t>(d.y) +
                             static_cast<std::size_t>(y)) *
                            static_cast<std::size_t>(d.x);
                        for (int x = lo.x; x < hi.x; ++x) {
                            const T v = data[row + static_cast<std::size_t>(x)];
                            if (first) {
                                mn = mx = v;
                                first = false;
                            }
                            mn = std::min(mn, v);
                            mx = std::max(mx, v);
                        }
                    }
                const std::size_t index =
                    (static_cast<std::size_t>(bz) * static_cast<std::size_t>(grid.y) +
                     static_cast<std::size_t>(by)) *
                        static_cast<std::size_t>(grid.x) +
                    static_cast<std::size_t>(bx);
                out[index] = glm::vec2((static_cast<double>(mn) - range.min) / span,
                                       (static_cast<double>(mx) - range.min) / span);
            }
}

template <typename T>
void buildAll(const Volume& volume, glm::ivec3 grid, std::vector<glm::vec2>& out) {
    parallelRanges(static_cast<std::size_t>(grid.z), 8, [&](std::size_t z0, std::size_t z1) {
        brickRange<T>(volume, grid, static_cast<int>(z0), static_cast<int>(z1), out);
    });
}

}  // namespace

std::shared_ptr<BrickGrid> BrickGrid::build(const Volume& volume) {
    auto grid = std::make_shared<BrickGrid>();
    grid->mGridDims = (volume.dims + BRICK_SIZE - 1) / BRICK_SIZE;
    grid->mMinMax.resize(static_cast<std::size_t>(grid->mGridDims.x) *
                         static_cast<std::size_t>(grid->mGridDims.y) *
                         static_cast<std::size_t>(grid->mGridDims.z));
    volume.valueRange();  // fill the cache before threads read it
    switch (volume.type) {
        case ScalarType::UInt8:
            buildAll<std::uint8_t>(volume, grid->mGridDims, grid->mMinMax);
            break;
        case ScalarType::UInt16:
            buildAll<std::uint16_t>(volume, grid->mGridDims, grid->mMinMax);
            break;
        case ScalarType::Int16:
            buildAll<std::int16_t>(volume, grid->mGridDims, grid->mMinMax);
            break;
        case ScalarType::Float32:
            buildAll<float>(volume, grid->mGridDims, grid->mMinMax);
            break;
    }
    return grid;
}

std::vector<std::uint8_t> chebyshevDistance(const std::vector<bool>& occupied, glm::ivec3 dims) {
    const auto index = [&](int x, int y, int z) {
        return (static_cast<std::size_t>(z) * static_cast<std::size_t>(dims.y) +
                static_cast<std::size_t>(y)) *
                   static_cast<std::size_t>(dims.x) +
               static_cast<std::size_t>(x);
    };
    std::vector<std::uint8_t> dist(occupied.size());
    for (std::size_t i = 0; i < occupied.size(); ++i) dist[i] = occupied[i] ? 0 : 255;
    // Forward pass takes the already-visited half of the 26-neighbourhood,
    // the backward pass the other half; with unit weights this is exact for
    // the chessboard metric.
    auto relax = [&](int x, int y, int z, int sign) {
        int best = dist[index(x, y, z)];
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int order = dz * 9 + dy * 3 + dx;
                    if (order * sign >= 0) continue;  // only already-visited neighbours
                    const int nx = x + dx, ny = y + dy, nz = z + dz;
                    if (nx < 0 || ny < 0 || nz < 0 || nx >= dims.x || ny >= dims.y || nz >= dims.z)
                        continue;
                    best = std::min(best, dist[index(nx, ny, nz)] + 1);
                }
        dist[index(x, y, z)] = static_cast<std::uint8_t>(std::min(best, 255));
    };
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) relax(x, y, z, +1);
    for (int z = dims.z - 1; z >= 0; --z)
        for (int y = dims.y - 1; y >= 0; --y)
            for (int x = dims.x - 1; x >= 0; --x) relax(x, y, z, -1);
    return dist;
}

std::shared_ptr<OccupancyGrid> OccupancyGrid::build(const BrickGrid& bricks,
                                                    const std::vector<glm::vec4>& opacityTable) {
    // Prefix counts of non-zero opacity entries answer "any visible entry in
    // [lo, hi]" in O(1) per brick.
    const int n = static_cast<int>(opacityTable.size());
    std::vector<int> visiblePrefix(static_cast<std::size_t>(n) + 1, 0);
    for (int i = 0; i < n; ++i)
        visiblePrefix[static_cast<std::size_t>(i) + 1] =
            visiblePrefix[static_cast<std::size_t>(i)] +
            (opacityTable[static_cast<std::size_t>(i)].a > 0.0f ? 1 : 0);

    const auto& minMax = bricks.minMax();
    std::vector<bool> occupied(minMax.size());
    std::size_t emptyCount = 0;
    for (std::size_t i = 0; i < minMax.size(); ++i) {
        // The shader interpolates between table entries, so widen to the
        // neighbouring entries.
        const int lo =
            std::clamp(static_cast<int>(minMax[i].x * static_cast<float>(n - 1)), 0, n - 1);
        const int hi =
            std::clamp(static_cast<int>(minMax[i].y * static_cast<float>(n - 1)) + 1, 0, n - 1);
        occupied[i] = visiblePrefix[static_cast<std::size_t>(hi) + 1] -
                          visiblePrefix[static_cast<std::size_t>(lo)] >
                      0;
        if (!occupied[i]) ++emptyCount;
    }
    auto grid = std::make_shared<OccupancyGrid>();
    grid->mGridDims = bricks.gridDims();
    grid->mDistances = chebyshevDistance(occupied, grid->mGridDims);
    grid->mEmptyFraction =
        minMax.empty() ? 0.0 : static_cast<double>(emptyCount) / static_cast<double>(minMax.size());
    grid->mTexture = createTexture(GL_TEXTURE_3D);
    const GLuint id = grid->mTexture.id();
    glTextureStorage3D(id, 1, GL_R8UI, grid->mGridDims.x, grid->mGridDims.y, grid->mGridDims.z);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTextureSubImage3D(id, 0, 0, 0, 0, grid->mGridDims.x, grid->mGridDims.y, grid->mGridDims.z,
                        GL_RED_INTEGER, GL_UNSIGNED_BYTE, grid->mDistances.data());
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return grid;
}

}  // namespace obscura
