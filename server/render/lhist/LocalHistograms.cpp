#include "render/lhist/LocalHistograms.h"

#include <algorithm>
#include <cmath>

namespace obscura {

std::vector<SphereOffset> sphereOffsets(int radius, glm::dvec3 spacing) {
    const double minSpacing = std::min({spacing.x, spacing.y, spacing.z});
    const glm::dvec3 scale = spacing / minSpacing;  // d_min units per voxel step
    const glm::ivec3 extent(static_cast<int>(std::floor(radius / scale.x + 1e-9)),
                            static_cast<int>(std::floor(radius / scale.y + 1e-9)),
                            static_cast<int>(std::floor(radius / scale.z + 1e-9)));
    const double limit = static_cast<double>(radius) * radius + 1e-9;
    std::vector<SphereOffset> offsets;
    for (int dz = -extent.z; dz <= extent.z; ++dz)
        for (int dy = -extent.y; dy <= extent.y; ++dy)
            for (int dx = -extent.x; dx <= extent.x; ++dx) {
                if (dx == 0 && dy == 0 && dz == 0) continue;
                const glm::dvec3 p = glm::dvec3(dx, dy, dz) * scale;
                const double d2 = glm::dot(p, p);
                if (d2 > limit) continue;
                const glm::vec3 position(p);
                offsets.push_back({glm::ivec3(dx, dy, dz), position, static_cast<float>(1.0 / d2),
                                   glm::length(position)});
            }
    return offsets;
}

BinnedVolume::BinnedVolume(const Volume& volume, int bins)
    : mDims(volume.dims), mBins(bins), mBin(volume.voxelCount()), mValue(volume.voxelCount()) {
    const double minSpacing = std::min({volume.spacing.x, volume.spacing.y, volume.spacing.z});
    mSpacingOverMin = glm::vec3(volume.spacing / minSpacing);
    std::size_t i = 0;
    for (int z = 0; z < mDims.z; ++z)
        for (int y = 0; y < mDims.y; ++y)
            for (int x = 0; x < mDims.x; ++x, ++i) {
                const double f = std::clamp(volume.normalised(volume.valueAt(x, y, z)), 0.0, 1.0);
                mValue[i] = static_cast<float>(f);
                mBin[i] =
                    static_cast<std::uint16_t>(std::min(bins - 1, static_cast<int>(f * bins)));
            }
}

glm::vec3 BinnedVolume::gradientAt(int x, int y, int z) const {
    auto axis = [&](int c, int i, int n, glm::ivec3 unit) {
        const int lo = std::max(0, i - 1);
        const int hi = std::min(n - 1, i + 1);
        if (hi == lo) return 0.0f;
        const glm::ivec3 a = glm::ivec3(x, y, z) + unit * (lo - i);
        const glm::ivec3 b = glm::ivec3(x, y, z) + unit * (hi - i);
        return (valueAt(b.x, b.y, b.z) - valueAt(a.x, a.y, a.z)) /
               (static_cast<float>(hi - lo) * mSpacingOverMin[c]);
    };
    return {axis(0, x, mDims.x, {1, 0, 0}), axis(1, y, mDims.y, {0, 1, 0}),
            axis(2, z, mDims.z, {0, 0, 1})};
}

LocalHistogramKernel::LocalHistogramKernel(const BinnedVolume& volume, int radius,
                                           glm::dvec3 spacing)
    : mVolume(volume), mRadius(radius), mOffsets(sphereOffsets(radius, spacing)) {
    const glm::ivec3 dims = volume.dims();
    for (const SphereOffset& o : mOffsets) {
        mLinear.push_back((static_cast<std::ptrdiff_t>(o.step.z) * dims.y + o.step.y) * dims.x +
                          o.step.x);
        mExtent = glm::max(mExtent, glm::abs(o.step));
    }
    // Plane voxels count half in each hemisphere and the sphere is point
    // symmetric, so each hemisphere holds exactly half of the offsets.
    mNormalisation = mOffsets.empty() ? 1.0f : 2.0f / static_cast<float>(mOffsets.size());
}

void LocalHistogramKernel::compute(int x, int y, int z, SparseHistogram& forward,
                                   SparseHistogram& backward) const {
    forward.clear();
    backward.clear();
    glm::vec3 g = mVolume.gradientAt(x, y, z);
    // A flat neighbourhood has no preferred side; any fixed split will do
    // (the renderer uses both hemispheres there).
    if (glm::dot(g, g) < 1e-12f) g = glm::vec3(0.0f, 0.0f, 1.0f);
    // Offsets this close to the plane (relative to |g| |p|) count as on it.
    const float planeTolerance = 1e-5f * glm::length(g);
    const glm::ivec3 dims = mVolume.dims();
    const glm::ivec3 p(x, y, z);
    const bool inside = glm::all(glm::greaterThanEqual(p - mExtent, glm::ivec3(0))) &&
                        glm::all(glm::lessThan(p + mExtent, dims));
    const std::size_t centre = mVolume.index(x, y, z);
    const std::uint16_t* bins = mVolume.binData();
    for (std::size_t k = 0; k < mOffsets.size(); ++k) {
        const SphereOffset& o = mOffsets[k];
        if (!inside) {
            const glm::ivec3 q = p + o.step;
            if (glm::any(glm::lessThan(q, glm::ivec3(0))) ||
                glm::any(glm::greaterThanEqual(q, dims)))
                continue;
        }
        const std::uint16_t bin =
            bins[static_cast<std::size_t>(static_cast<std::ptrdiff_t>(centre) + mLinear[k])];
        const float side = glm::dot(o.position, g);
        const float tolerance = planeTolerance * o.length;
        if (side > tolerance) {
            forward.add(bin, o.weight);
        } else if (side < -tolerance) {
            backward.add(bin, o.weight);
        } else {
            forward.add(bin, 0.5f * o.weight);
            backward.add(bin, 0.5f * o.weight);
        }
    }
    forward.scale(mNormalisation);
    backward.scale(mNormalisation);
}

}  // namespace obscura
