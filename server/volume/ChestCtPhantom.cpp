#include "obscura/volume/ChestCtPhantom.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace obscura {
namespace {

using V = ChestCtValues;

constexpr double EXTENT_X = 340.0;  // mm
constexpr double EXTENT_Z = 240.0;
constexpr double DEG = std::numbers::pi / 180.0;

struct P {
    double x, y, z;  // mm from the volume's centre: to the left, up, to the front
};

// Approximate signed distance (mm, negative inside) to an ellipsoid: exact
// on the axes, good enough for a one-voxel partial-volume ramp.
double ellipsoid(P p, P centre, P axes) {
    const double qx = (p.x - centre.x) / axes.x;
    const double qy = (p.y - centre.y) / axes.y;
    const double qz = (p.z - centre.z) / axes.z;
    return (std::sqrt(qx * qx + qy * qy + qz * qz) - 1.0) * std::min({axes.x, axes.y, axes.z});
}

// An elliptic cylinder along y.
double cylinderY(P p, double cx, double cz, double ax, double az) {
    const double qx = (p.x - cx) / ax;
    const double qz = (p.z - cz) / az;
    return (std::sqrt(qx * qx + qz * qz) - 1.0) * std::min(ax, az);
}

// A vertical disc-shaped cylinder (radius r, half height h) centred at c.
double cappedCylinder(P p, P c, double r, double h) {
    const double radial = std::hypot(p.x - c.x, p.z - c.z) - r;
    const double axial = std::abs(p.y - c.y) - h;
    const double out = std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
    return out + std::min(std::max(radial, axial), 0.0);
}

// Distance to the segment a-b minus `radius`: a capsule.
double capsule(P p, P a, P b, double radius) {
    const P ab{b.x - a.x, b.y - a.y, b.z - a.z};
    const P ap{p.x - a.x, p.y - a.y, p.z - a.z};
    const double t = std::clamp((ap.x * ab.x + ap.y * ab.y + ap.z * ab.z) /
                                    (ab.x * ab.x + ab.y * ab.y + ab.z * ab.z),
                                0.0, 1.0);
    const P d{ap.x - t * ab.x, ap.y - t * ab.y, ap.z - t * ab.z};
    return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) - radius;
}

// Rib `k` (0 at the top) of the side with x > 0, mirrored for the other:
// a tube of radius 5.5 mm along an elliptical arc around the chest that
// runs from beside the spine to the front and drops 45 mm on the way.
// Returns the distance and whether the nearest part is cartilage.
struct RibHit {
    double distance;
    bool cartilage;
};
constexpr double RIB_TOP = 150.0;  // y of the first rib beside the spine
constexpr double RIB_PITCH = 26.0;
constexpr double RIB_DROP = 45.0;  // from the back to the front
RibHit rib(P p, int k) {
    const double yBack = RIB_TOP - RIB_PITCH * k;
    // Cheap reject first: the rib spans [yBack - RIB_DROP, yBack] plus its radius.
    if (p.y > yBack + 12.0 || p.y < yBack - RIB_DROP - 12.0) return {1e9, false};
    const double grow = std::sin(std::numbers::pi * (k + 1) / 12.0);
    const double a = 95.0 + 45.0 * grow;
    const double c = 78.0 + 12.0 * grow;
    const double qx = std::abs(p.x) / a;
    const double qz = (p.z + 10.0) / c;
    const double phi = std::atan2(qz, qx);
    const double start = -80.0 * DEG;
    const double end = (k < 7 ? 75.0 : 35.0) * DEG;  // the lowest ribs float
    if (phi < start || phi > end) return {1e9, false};
    const double yArc = yBack - RIB_DROP * (phi - start) / (75.0 * DEG - start);
    const double localRadius = std::hypot(a * std::cos(phi), c * std::sin(phi));
    const double radial = (std::hypot(qx, qz) - 1.0) * localRadius;
    return {std::hypot(radial, p.y - yArc) - 5.5, phi > 45.0 * DEG};
}

// Blends `material` over `value` by the coverage of a shape `d` mm away
// (negative inside): a one-voxel ramp keeps gradients smooth.
void paint(double& value, double d, double voxelMm, double material) {
    const double cover = std::clamp(0.5 - d / voxelMm, 0.0, 1.0);
    value += (material - value) * cover;
}

// Bone with a cortical shell `shell` mm thick over a cancellous core.
void paintBone(double& value, double d, double voxelMm, double shell) {
    paint(value, d, voxelMm, V::CORTICAL_BONE);
    paint(value, d + shell, voxelMm, V::CANCELLOUS_BONE);
}

double spine(double value, P p, double h) {
    if (std::abs(p.x) > 50.0 || p.z > -45.0) return value;  // beyond every part of it
    paint(value, cylinderY(p, 0.0, -72.0, 20.0, 18.0), h, V::DISC);
    // Vertebrae every 28 mm: only the nearest one can touch p.
    const double level = std::round(p.y / 28.0) * 28.0;
    paintBone(value, cappedCylinder(p, {0.0, level, -72.0}, 20.0, 11.0), h, 2.5);
    const double arch = std::min({ellipsoid(p, {0.0, level, -100.0}, {22.0, 10.0, 14.0}),
                                  ellipsoid(p, {0.0, level - 6.0, -118.0}, {6.0, 10.0, 16.0}),
                                  ellipsoid(p, {28.0, level, -90.0}, {16.0, 6.0, 7.0}),
                                  ellipsoid(p, {-28.0, level, -90.0}, {16.0, 6.0, 7.0})});
    paintBone(value, arch, h, 2.0);
    paint(value, cylinderY(p, 0.0, -100.0, 8.0, 8.0), h, V::CSF);
    return value;
}

double ribsAndSternum(double value, P p, double h) {
    RibHit nearest{1e9, false};
    for (int k = 0; k < 11; ++k) {
        const RibHit hit = rib(p, k);
        if (hit.distance < nearest.distance) nearest = hit;
    }
    if (nearest.cartilage)
        paint(value, nearest.distance, h, V::CARTILAGE);
    else
        paintBone(value, nearest.distance, h, 1.8);
    paintBone(value, ellipsoid(p, {0.0, 50.0, 84.0}, {18.0, 90.0, 6.0}), h, 1.5);
    // The clavicles, from the top of the sternum out to the shoulders.
    const P clavicle{std::abs(p.x), p.y, p.z};
    paintBone(value, capsule(clavicle, {14.0, 150.0, 86.0}, {135.0, 162.0, 20.0}, 6.5), h, 2.0);
    return value;
}

double chestValue(P p, double h) {
    const double body = cylinderY(p, 0.0, 0.0, 160.0, 105.0);
    if (body > h) return V::AIR;
    double value = V::AIR;
    paint(value, body, h, V::FAT);
    paint(value, cylinderY(p, 0.0, 0.0, 150.0, 95.0), h, V::SOFT_TISSUE);
    paint(value, ellipsoid(p, {72.0, 25.0, -5.0}, {55.0, 125.0, 72.0}), h, V::LUNG);
    paint(value, ellipsoid(p, {-72.0, 25.0, -5.0}, {55.0, 125.0, 72.0}), h, V::LUNG);
    paint(value, ellipsoid(p, {18.0, -30.0, 28.0}, {55.0, 52.0, 45.0}), h, V::BLOOD);
    paint(value, cylinderY(p, 25.0, -45.0, 12.0, 12.0), h, V::CONTRAST_BLOOD);
    value = spine(value, p, h);
    return ribsAndSternum(value, p, h);
}

}  // namespace

Volume makeChestCtPhantom(int size) {
    size = std::clamp(size, 16, 512);
    const double h = EXTENT_X / size;
    const int depth = std::max(1, static_cast<int>(std::lround(EXTENT_Z / h)));
    // Index axes as a DICOM axial series in LPS: x to the patient's left, y
    // to the back, z to the head; the shapes above are in x (left), y (up),
    // z (front).
    const glm::ivec3 dims(size, depth, size);
    Volume volume(dims, ScalarType::Int16);
    auto* out = volume.dataAs<std::int16_t>();
    std::size_t i = 0;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x, ++i) {
                const P p{(x + 0.5 - 0.5 * dims.x) * h, (z + 0.5 - 0.5 * dims.z) * h,
                          (0.5 * dims.y - y - 0.5) * h};
                out[i] = static_cast<std::int16_t>(std::lround(chestValue(p, h)));
            }
    volume.name = "chest-ct-phantom";
    volume.modality = "CT";
    volume.spacing = glm::dvec3(h);
    return volume;
}

}  // namespace obscura
