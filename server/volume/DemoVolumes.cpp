#include "obscura/volume/DemoVolumes.h"

#include "obscura/volume/ChestCtPhantom.h"
#include "obscura/volume/StressVolumes.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

namespace obscura {

namespace {

constexpr int DEFAULT_SIZE = 128;
constexpr int MAX_SIZE = 512;

// Coverage of a voxel by a shape whose signed distance (in voxels, negative
// inside) is d: a one-voxel linear ramp, which keeps gradients smooth.
double coverage(double d) {
    return std::clamp(0.5 - d, 0.0, 1.0);
}

struct Ellipsoid {
    double value;
    double x0, y0, z0;  // centre in [-1,1]^3
    double a, b, c;     // semi-axes
    double phiDeg;      // rotation about z
};

// Geometry of the 3D Shepp-Logan phantom as tabulated by Kak & Slaney
// ("Principles of Computerized Tomographic Imaging", 3D head phantom). Their
// grey levels (2, -0.98, -0.02, -0.02, 0.02, 0.02, 0.01, 0.01, 0.02, -0.02)
// leave the brain structures at 1% contrast; these are Toft-style "modified"
// levels so every structure is visible after mapping [0,1] to uint8.
constexpr Ellipsoid PHANTOM[] = {
    {1.0, 0.0, 0.0, 0.0, 0.69, 0.92, 0.9, 0.0},           // skull
    {-0.8, 0.0, 0.0, 0.0, 0.6624, 0.874, 0.88, 0.0},      // brain
    {-0.2, -0.22, 0.0, -0.25, 0.41, 0.16, 0.21, 108.0},   // ventricles
    {-0.2, 0.22, 0.0, -0.25, 0.31, 0.11, 0.22, 72.0},     //
    {0.1, 0.0, 0.35, -0.25, 0.21, 0.25, 0.5, 0.0},        // inner structures
    {0.1, 0.0, 0.1, -0.25, 0.046, 0.046, 0.046, 0.0},     //
    {0.1, -0.08, -0.65, -0.25, 0.046, 0.023, 0.02, 0.0},  //
    {0.1, 0.06, -0.65, -0.25, 0.046, 0.023, 0.02, 90.0},  //
    {0.1, 0.06, -0.105, 0.625, 0.056, 0.04, 0.1, 90.0},   //
    {-0.1, 0.0, 0.1, 0.625, 0.056, 0.056, 0.1, 0.0},      //
};

struct Sphere {
    double value;
    double x0, y0, z0, r;
};

// Outside the head (|x| - r > 0.69, the skull's x semi-axis) and inside the box.
constexpr Sphere PHANTOM_SPHERES[] = {
    {0.4, 0.85, -0.7, 0.55, 0.08},
    {0.6, -0.85, 0.7, -0.55, 0.07},
    {0.8, 0.85, 0.65, -0.3, 0.06},
    {1.0, -0.85, -0.65, 0.3, 0.07},
};

// Adds value*coverage of an ellipsoid to `acc` over its bounding box only.
void addEllipsoid(std::vector<float>& acc, int size, const Ellipsoid& e) {
    const double phi = e.phiDeg * std::numbers::pi / 180.0;
    const double cp = std::cos(phi);
    const double sp = std::sin(phi);
    const double half = 0.5 * size;
    const double reach = std::max({e.a, e.b, e.c});
    const auto range = [&](double centre, double extent, int& lo, int& hi) {
        lo = std::max(0, static_cast<int>(std::floor((centre - extent + 1.0) * half - 1.5)));
        hi = std::min(size - 1, static_cast<int>(std::ceil((centre + extent + 1.0) * half + 1.5)));
    };
    int x0, x1, y0, y1, z0, z1;
    range(e.x0, reach, x0, x1);
    range(e.y0, reach, y0, y1);
    range(e.z0, e.c, z0, z1);
    const double ia2 = 1.0 / (e.a * e.a);
    const double ib2 = 1.0 / (e.b * e.b);
    const double ic2 = 1.0 / (e.c * e.c);
    // Beyond this q^2 a voxel is more than a voxel outside: no coverage.
    const double skip = std::pow(1.0 + 1.0 / (std::min({e.a, e.b, e.c}) * half), 2.0);
    const auto s = static_cast<std::size_t>(size);
    for (int z = z0; z <= z1; ++z) {
        const double pz = (z + 0.5) / half - 1.0 - e.z0;
        for (int y = y0; y <= y1; ++y) {
            const double py = (y + 0.5) / half - 1.0 - e.y0;
            for (int x = x0; x <= x1; ++x) {
                const double px = (x + 0.5) / half - 1.0 - e.x0;
                const double u = px * cp + py * sp;
                const double v = -px * sp + py * cp;
                const double q2 = u * u * ia2 + v * v * ib2 + pz * pz * ic2;
                double cover;
                if (q2 > skip) {
                    continue;
                } else if (q2 < 1e-12) {
                    cover = 1.0;
                } else {
                    // First-order distance to the surface q = 1: (q-1)/|grad q|.
                    const double q = std::sqrt(q2);
                    const double gu = u * ia2;
                    const double gv = v * ib2;
                    const double gz = pz * ic2;
                    const double grad = std::sqrt(gu * gu + gv * gv + gz * gz) / q;
                    cover = coverage((q - 1.0) / grad * half);
                }
                if (cover > 0.0) {
                    acc[(static_cast<std::size_t>(z) * s + static_cast<std::size_t>(y)) * s +
                        static_cast<std::size_t>(x)] += static_cast<float>(e.value * cover);
                }
            }
        }
    }
}

struct Vec3 {
    double x, y, z;
};

// Signed distance to an axis-aligned box (centre, half extents) after a
// rotation by `angle` about y.
double boxDistance(Vec3 p, Vec3 centre, Vec3 halfSize, double cosA, double sinA) {
    const double dx = p.x - centre.x;
    const double dz = p.z - centre.z;
    const double lx = std::abs(dx * cosA - dz * sinA) - halfSize.x;
    const double ly = std::abs(p.y - centre.y) - halfSize.y;
    const double lz = std::abs(dx * sinA + dz * cosA) - halfSize.z;
    const double ox = std::max(lx, 0.0);
    const double oy = std::max(ly, 0.0);
    const double oz = std::max(lz, 0.0);
    return std::sqrt(ox * ox + oy * oy + oz * oz) + std::min(std::max({lx, ly, lz}), 0.0);
}

std::uint8_t toByte(double v) {
    return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 255.0)));
}

}  // namespace

Volume makeSheppLoganPhantom(int size) {
    size = std::clamp(size, 1, MAX_SIZE);
    const auto s = static_cast<std::size_t>(size);
    std::vector<float> acc(s * s * s, 0.0f);
    for (const Ellipsoid& e : PHANTOM) addEllipsoid(acc, size, e);
    for (const Sphere& sp : PHANTOM_SPHERES) {
        addEllipsoid(acc, size, {sp.value, sp.x0, sp.y0, sp.z0, sp.r, sp.r, sp.r, 0.0});
    }
    Volume volume(glm::ivec3(size), ScalarType::UInt8);
    auto* out = volume.dataAs<std::uint8_t>();
    for (std::size_t i = 0; i < acc.size(); ++i) out[i] = toByte(acc[i] * 255.0);
    volume.name = "shepp-logan-phantom";
    volume.modality = "synthetic";
    volume.spacing = glm::dvec3(1.0);
    return volume;
}

Volume makeSheppLoganLabels(int size) {
    size = std::clamp(size, 1, MAX_SIZE);
    const auto s = static_cast<std::size_t>(size);
    Volume volume(glm::ivec3(size), ScalarType::UInt8);
    auto* out = volume.dataAs<std::uint8_t>();
    const double half = 0.5 * size;
    // Later ellipsoids lie inside earlier ones (the brain in the skull), so
    // the last one containing a voxel centre names it.
    const auto paint = [&](const Ellipsoid& e, std::uint8_t id) {
        const double phi = e.phiDeg * std::numbers::pi / 180.0;
        const double cp = std::cos(phi);
        const double sp = std::sin(phi);
        for (int z = 0; z < size; ++z) {
            const double pz = ((z + 0.5) / half - 1.0 - e.z0) / e.c;
            for (int y = 0; y < size; ++y) {
                const double py = (y + 0.5) / half - 1.0 - e.y0;
                for (int x = 0; x < size; ++x) {
                    const double px = (x + 0.5) / half - 1.0 - e.x0;
                    const double u = (px * cp + py * sp) / e.a;
                    const double v = (-px * sp + py * cp) / e.b;
                    if (u * u + v * v + pz * pz <= 1.0)
                        out[(static_cast<std::size_t>(z) * s + static_cast<std::size_t>(y)) * s +
                            static_cast<std::size_t>(x)] = id;
                }
            }
        }
    };
    std::uint8_t id = 1;
    for (const Ellipsoid& e : PHANTOM) paint(e, id++);
    for (const Sphere& sp : PHANTOM_SPHERES)
        paint({sp.value, sp.x0, sp.y0, sp.z0, sp.r, sp.r, sp.r, 0.0}, id++);
    volume.name = "shepp-logan-phantom-labels";
    volume.modality = "labels";
    volume.spacing = glm::dvec3(1.0);
    return volume;
}

namespace {

// The Cornell box geometry (DemoVolumes.h). `hardEdges`: a material covers
// a voxel whose ramped coverage is at least one half, fully, so every voxel
// holds exactly one material's value (or 0) and no ramp value below it.
Volume makeCornell(int size, bool hardEdges) {
    size = std::clamp(size, 1, MAX_SIZE);
    const auto cover = [hardEdges](double d) {
        const double c = coverage(d);
        return hardEdges ? (c >= 0.5 ? 1.0 : 0.0) : c;
    };
    const double n = size;
    // The half voxel puts wall surfaces mid-voxel, so they get a ramp voxel.
    const double wall = std::max(2.0, n / 32.0) + 0.5;
    const double radius = 0.17 * n;
    const Vec3 sphereCentre{0.34 * n, wall + radius, 0.60 * n};
    const Vec3 boxHalf{0.14 * n, 0.27 * n, 0.14 * n};
    const Vec3 boxCentre{0.68 * n, wall + boxHalf.y, 0.38 * n};
    const double angle = 18.0 * std::numbers::pi / 180.0;
    const double cosA = std::cos(angle);
    const double sinA = std::sin(angle);

    Volume volume(glm::ivec3(size), ScalarType::UInt8);
    auto* out = volume.dataAs<std::uint8_t>();
    std::size_t i = 0;
    for (int z = 0; z < size; ++z) {
        const double pz = z + 0.5;
        for (int y = 0; y < size; ++y) {
            const double py = y + 0.5;
            // Terms that do not depend on x.
            const double white =
                std::max({cover(py - wall), cover(n - wall - py), cover(n - wall - pz)}) *
                CornellValues::WHITE;
            for (int x = 0; x < size; ++x, ++i) {
                const double px = x + 0.5;
                double v = white;
                v = std::max(v, cover(px - wall) * CornellValues::LEFT_WALL);
                v = std::max(v, cover(n - wall - px) * CornellValues::RIGHT_WALL);
                const double dx = px - sphereCentre.x;
                const double dy = py - sphereCentre.y;
                const double dz = pz - sphereCentre.z;
                const double sphere = std::sqrt(dx * dx + dy * dy + dz * dz) - radius;
                if (sphere < 1.0) v = std::max(v, cover(sphere) * CornellValues::SPHERE);
                const double box = boxDistance({px, py, pz}, boxCentre, boxHalf, cosA, sinA);
                if (box < 1.0) v = std::max(v, cover(box) * CornellValues::BOX);
                out[i] = toByte(v);
            }
        }
    }
    // Both names contain "cornell", which picks the cornell TF preset.
    volume.name = hardEdges ? "cornell-box-hard" : "cornell-box";
    volume.modality = "synthetic";
    volume.spacing = glm::dvec3(1.0);
    return volume;
}

}  // namespace

Volume makeCornellBox(int size) {
    return makeCornell(size, false);
}

Volume makeHardCornellBox(int size) {
    return makeCornell(size, true);
}

Result<Volume> makeDemoVolume(std::string_view spec) {
    const std::string valid =
        "valid: demo:chest-ct, demo:phantom, demo:phantom-labels, demo:cornell, demo:cornell-hard, "
        "demo:floaters, demo:shells, demo:noisy, demo:sheet, demo:voxel, optionally with :SIZE "
        "(1.." +
        std::to_string(MAX_SIZE) + "), e.g. demo:phantom:64";
    std::string_view rest = spec;
    if (rest.substr(0, 5) != "demo:") {
        return makeError("makeDemoVolume(): '" + std::string(spec) + "' is not a demo volume; " +
                         valid);
    }
    rest.remove_prefix(5);
    int size = DEFAULT_SIZE;
    const std::size_t colon = rest.find(':');
    const std::string_view name = rest.substr(0, colon);
    if (colon != std::string_view::npos) {
        const std::string_view sizeText = rest.substr(colon + 1);
        int parsed = 0;
        const auto [ptr, ec] =
            std::from_chars(sizeText.data(), sizeText.data() + sizeText.size(), parsed);
        if (sizeText.empty() || ec != std::errc{} || ptr != sizeText.data() + sizeText.size() ||
            parsed < 1 || parsed > MAX_SIZE) {
            return makeError("makeDemoVolume(): '" + std::string(spec) + "': size '" +
                             std::string(sizeText) + "' must be an integer in 1.." +
                             std::to_string(MAX_SIZE));
        }
        size = parsed;
    }
    if (name == "chest-ct") return makeChestCtPhantom(std::max(size, 16));
    if (name == "phantom") return makeSheppLoganPhantom(size);
    if (name == "phantom-labels") return makeSheppLoganLabels(size);
    if (name == "cornell") return makeCornellBox(size);
    if (name == "cornell-hard") return makeHardCornellBox(size);
    const int stressSize = colon == std::string_view::npos ? 64 : size;
    if (name == "floaters") return makeFloatersVolume(stressSize);
    if (name == "shells") return makeShellsVolume(stressSize);
    if (name == "noisy") return makeNoisyVolume(stressSize);
    if (name == "sheet") return makeSheetVolume(colon == std::string_view::npos ? 32 : size);
    if (name == "voxel") return makeSingleVoxelVolume();
    return makeError("makeDemoVolume(): unknown demo volume '" + std::string(spec) + "'; " + valid);
}

}  // namespace obscura
