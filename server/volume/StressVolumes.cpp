#include "obscura/volume/StressVolumes.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

// Anti-aliased coverage of a voxel by a shape with signed distance d (voxels).
double coverage(double d) {
    return std::clamp(0.5 - d, 0.0, 1.0);
}

Volume makeBlank(int size, const char* name) {
    Volume v(glm::ivec3(size), ScalarType::UInt8);
    v.name = name;
    v.modality = "synthetic";
    return v;
}

}  // namespace

Volume makeFloatersVolume(int size) {
    size = std::max(size, 8);
    Volume v = makeBlank(size, "floaters");
    const double s = size;
    const double wallFront = 0.70 * s;  // wall occupies z in [0.70, 0.95] * size
    const double wallBack = 0.95 * s;
    struct Ball {
        double x, y, z, r;
    };
    const Ball balls[] = {{0.30, 0.35, 0.35, 0.06},
                          {0.65, 0.40, 0.25, 0.05},
                          {0.45, 0.70, 0.40, 0.07},
                          {0.75, 0.72, 0.30, 0.04}};
    for (int z = 0; z < size; ++z)
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double pz = z + 0.5;
                double c = coverage(std::max(wallFront - pz, pz - wallBack));
                for (const Ball& b : balls) {
                    const double d =
                        std::hypot(x + 0.5 - b.x * s, y + 0.5 - b.y * s, pz - b.z * s) - b.r * s;
                    c = std::max(c, coverage(d));
                }
                v.setValue(x, y, z, 200.0 * c);
            }
    v.invalidateCache();
    return v;
}

Volume makeShellsVolume(int size) {
    size = std::max(size, 8);
    Volume v = makeBlank(size, "shells");
    const double centre = 0.5 * size;
    const double thickness = std::max(1.0, size / 48.0);
    for (int z = 0; z < size; ++z)
        for (int y = 0; y < size; ++y)
            for (int x = 0; x < size; ++x) {
                const double r = std::hypot(x + 0.5 - centre, y + 0.5 - centre, z + 0.5 - centre);
                double c = 0.0;
                for (double shell : {0.15, 0.25, 0.35, 0.45}) {
                    const double d = std::abs(r - shell * size) - 0.5 * thickness;
                    c = std::max(c, coverage(d));
                }
                v.setValue(x, y, z, 220.0 * c);
            }
    v.invalidateCache();
    return v;
}

Volume makeNoisyVolume(int size) {
    Volume v = makeSheppLoganPhantom(std::max(size, 8));
    v.name = "noisy-phantom";
    std::mt19937 rng(12345u);  // fixed seed: scenes must be reproducible
    std::normal_distribution<double> additive(0.0, 18.0);
    std::gamma_distribution<double> speckle(4.0, 0.25);  // mean 1, ultrasound-like
    for (int z = 0; z < v.dims.z; ++z)
        for (int y = 0; y < v.dims.y; ++y)
            for (int x = 0; x < v.dims.x; ++x)
                v.setValue(x, y, z, v.valueAt(x, y, z) * speckle(rng) + additive(rng));
    v.invalidateCache();
    return v;
}

Volume makeSingleVoxelVolume() {
    Volume v = makeBlank(1, "single-voxel");
    v.setValue(0, 0, 0, 200.0);
    v.invalidateCache();
    return v;
}

Volume makeSheetVolume(int size) {
    size = std::max(size, 2);
    Volume v(glm::ivec3(1, size, size), ScalarType::UInt8);
    v.name = "sheet";
    v.modality = "synthetic";
    for (int z = 0; z < size; ++z)
        for (int y = 0; y < size; ++y) v.setValue(0, y, z, 40.0 + 200.0 * ((y / 4 + z / 4) % 2));
    v.invalidateCache();
    return v;
}

}  // namespace obscura
