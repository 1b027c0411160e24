#include "obscura/render/PlaneOutline.h"

#include <cmath>

namespace obscura {

namespace {

// Keeps the part of a convex polygon where side(p) >= 0 (one clipping stage
// of Sutherland-Hodgman); new vertices lie where side crosses zero.
template <typename Side>
std::vector<glm::dvec3> clipAgainst(const std::vector<glm::dvec3>& polygon, Side side) {
    std::vector<glm::dvec3> out;
    const std::size_t n = polygon.size();
    for (std::size_t i = 0; i < n; ++i) {
        const glm::dvec3& a = polygon[i];
        const glm::dvec3& b = polygon[(i + 1) % n];
        const double sa = side(a);
        const double sb = side(b);
        if (sa >= 0.0) out.push_back(a);
        if ((sa >= 0.0) != (sb >= 0.0)) out.push_back(a + (b - a) * (sa / (sa - sb)));
    }
    return out;
}

}  // namespace

glm::dvec3 localFromPatient(const VolumeGeometry& volume, glm::dvec3 patient) {
    const glm::dvec3 spacing = volume.spacing();
    const glm::dvec3 size = glm::dvec3(volume.dims()) * spacing;
    return (volume.indexFromPatient(patient) + 0.5) * spacing - 0.5 * size;
}

std::vector<glm::vec3> planeOutlineInVolume(const VolumeGeometry& volume,
                                            const SliceGeometry& slice) {
    std::vector<glm::dvec3> polygon;
    for (const glm::dvec3& corner : slice.corners())
        polygon.push_back(volume.indexFromPatient(corner));
    const glm::dvec3 hi = glm::dvec3(volume.dims()) - 0.5;
    // Six stages, each adds at most one vertex: at most 4 + 6 = 10 vertices.
    for (int axis = 0; axis < 3 && !polygon.empty(); ++axis) {
        polygon = clipAgainst(polygon, [axis](const glm::dvec3& p) { return p[axis] + 0.5; });
        if (polygon.empty()) break;
        polygon =
            clipAgainst(polygon, [axis, hi](const glm::dvec3& p) { return hi[axis] - p[axis]; });
    }
    // A vertex on a face comes out twice (kept, then the crossing at it).
    std::vector<glm::dvec3> distinct;
    for (const glm::dvec3& p : polygon)
        if (distinct.empty() || glm::length(p - distinct.back()) > 1e-9) distinct.push_back(p);
    while (distinct.size() > 1 && glm::length(distinct.front() - distinct.back()) <= 1e-9)
        distinct.pop_back();
    polygon = std::move(distinct);
    std::vector<glm::vec3> local;
    if (polygon.size() < 3) return local;
    const glm::dvec3 spacing = volume.spacing();
    const glm::dvec3 size = glm::dvec3(volume.dims()) * spacing;
    for (const glm::dvec3& index : polygon)
        local.emplace_back((index + 0.5) * spacing - 0.5 * size);
    return local;
}

}  // namespace obscura
