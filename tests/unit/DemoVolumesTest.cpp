// Built-in demo volumes: shape, values and speed.
#include "obscura/volume/DemoVolumes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdlib>
#include <vector>

namespace obscura {
namespace {

int index(double u, int size) {
    return static_cast<int>((u + 1.0) * 0.5 * size);
}

// Connected components of non-zero voxels (6-neighbourhood).
int countComponents(const Volume& v) {
    const int nx = v.dims.x, ny = v.dims.y, nz = v.dims.z;
    std::vector<std::uint8_t> seen(v.voxelCount(), 0);
    const auto* d = v.dataAs<std::uint8_t>();
    const auto at = [&](int x, int y, int z) {
        return (static_cast<std::size_t>(z) * static_cast<std::size_t>(ny) +
                static_cast<std::size_t>(y)) *
                   static_cast<std::size_t>(nx) +
               static_cast<std::size_t>(x);
    };
    int components = 0;
    std::vector<std::array<int, 3>> stack;
    for (int z = 0; z < nz; ++z)
        for (int y = 0; y < ny; ++y)
            for (int x = 0; x < nx; ++x) {
                if (d[at(x, y, z)] == 0 || seen[at(x, y, z)]) continue;
                ++components;
                stack.push_back({x, y, z});
                seen[at(x, y, z)] = 1;
                while (!stack.empty()) {
                    const auto p = stack.back();
                    stack.pop_back();
                    const int n[6][3] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                         {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
                    for (const auto& o : n) {
                        const int qx = p[0] + o[0], qy = p[1] + o[1], qz = p[2] + o[2];
                        if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz)
                            continue;
                        const std::size_t q = at(qx, qy, qz);
                        if (d[q] == 0 || seen[q]) continue;
                        seen[q] = 1;
                        stack.push_back({qx, qy, qz});
                    }
                }
            }
    return components;
}

TEST(DemoVolumes, PhantomHasHeadSkullBrainAndEmptyCorners) {
    const Volume v = makeSheppLoganPhantom(64);
    EXPECT_EQ(v.dims, glm::ivec3(64));
    EXPECT_EQ(v.type, ScalarType::UInt8);
    EXPECT_EQ(v.modality, "synthetic");
    EXPECT_EQ(v.spacing, glm::dvec3(1.0));
    EXPECT_FALSE(v.name.empty());
    EXPECT_EQ(v.valueAt(0, 0, 0), 0.0);
    EXPECT_EQ(v.valueAt(63, 63, 63), 0.0);
    // Brain (skull minus 0.8) at the centre is 0.2 * 255.
    EXPECT_NEAR(v.valueAt(32, 32, 32), 51.0, 1.0);
    // Skull on the +y axis: between 0.874 and 0.92.
    EXPECT_EQ(v.valueAt(32, index(0.9, 64), 32), 255.0);
    EXPECT_EQ(v.valueRange().max, 255.0);
}

TEST(DemoVolumes, PhantomSpheresAreDisconnectedFromTheHead) {
    const Volume v = makeSheppLoganPhantom(128);
    // Sphere at (0.85, -0.7, 0.55): its centre is filled, the gap towards the head is empty.
    EXPECT_GT(v.valueAt(index(0.85, 128), index(-0.7, 128), index(0.55, 128)), 90.0);
    EXPECT_EQ(v.valueAt(index(0.73, 128), index(-0.7, 128), index(0.55, 128)), 0.0);
    EXPECT_EQ(countComponents(v), 5);  // head + 4 spheres
}

TEST(DemoVolumes, PhantomEdgesAreAntiAliased) {
    const Volume v = makeSheppLoganPhantom(128);
    const auto h = v.histogram(256);
    int intermediate = 0;
    for (int i = 52; i < 250; ++i) intermediate += h[static_cast<std::size_t>(i)] > 0;
    EXPECT_GT(intermediate, 50) << "expected ramp values between brain and skull";
}

TEST(DemoVolumes, CornellWallsHaveTheirValues) {
    const int n = 128;
    const Volume v = makeCornellBox(n);
    EXPECT_EQ(v.dims, glm::ivec3(n));
    EXPECT_EQ(v.modality, "synthetic");
    const int mid = n / 2;
    EXPECT_EQ(v.valueAt(1, mid, mid), CornellValues::LEFT_WALL);
    EXPECT_EQ(v.valueAt(n - 2, mid, mid), CornellValues::RIGHT_WALL);
    EXPECT_EQ(v.valueAt(mid, 1, mid), CornellValues::WHITE);       // floor
    EXPECT_EQ(v.valueAt(mid, n - 2, mid), CornellValues::WHITE);   // ceiling
    EXPECT_EQ(v.valueAt(mid, mid, n - 2), CornellValues::WHITE);   // back
    EXPECT_EQ(v.valueAt(mid, n - 20, 0), CornellValues::EMPTY);    // open front
    EXPECT_EQ(v.valueAt(mid, n - 20, mid), CornellValues::EMPTY);  // air
    // Sphere centre (0.34n, wall + 0.17n, 0.6n), box centre (0.68n, wall + 0.27n, 0.38n).
    EXPECT_EQ(v.valueAt(static_cast<int>(0.34 * n), 4 + static_cast<int>(0.17 * n),
                        static_cast<int>(0.6 * n)),
              CornellValues::SPHERE);
    EXPECT_EQ(v.valueAt(static_cast<int>(0.68 * n), 4 + static_cast<int>(0.27 * n),
                        static_cast<int>(0.38 * n)),
              CornellValues::BOX);
    // A ramp voxel between air and the left wall.
    bool ramp = false;
    for (int x = 0; x < 8; ++x) {
        const double value = v.valueAt(x, mid, mid);
        ramp = ramp || (value > 0 && value < CornellValues::LEFT_WALL);
    }
    EXPECT_TRUE(ramp);
}

// The hard-edged box: only material values, and the ramped box's geometry
// with each material wherever its ramp is at least half its value. Sizes 64
// (walls end mid-voxel) and 80 (walls end on a voxel face).
TEST(DemoVolumes, HardCornellHoldsOnlyMaterialValuesInTheRampedGeometry) {
    for (int n : {64, 80}) {
        SCOPED_TRACE(n);
        const Volume ramped = makeCornellBox(n);
        const Volume hard = makeHardCornellBox(n);
        ASSERT_EQ(hard.dims, glm::ivec3(n));
        EXPECT_NE(hard.name.find("cornell"), std::string::npos);  // picks the cornell TF
        const std::array<int, 6> values = {CornellValues::EMPTY,      CornellValues::LEFT_WALL,
                                           CornellValues::RIGHT_WALL, CornellValues::WHITE,
                                           CornellValues::SPHERE,     CornellValues::BOX};
        const double wallEnd = std::max(2.0, n / 32.0) + 0.5;  // the left wall's face
        int leftWallVoxels = 0;
        int rampedInLeftBandElsewhere = 0;
        for (int z = 0; z < n; ++z)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    const int h = static_cast<int>(hard.valueAt(x, y, z));
                    const int r = static_cast<int>(ramped.valueAt(x, y, z));
                    ASSERT_NE(std::find(values.begin(), values.end(), h), values.end())
                        << h << " at " << x << "," << y << "," << z;
                    // No material where the ramped box has less than half of it ...
                    ASSERT_GE(2 * r, h) << x << "," << y << "," << z;
                    // ... and none lost where it has more than half of the brightest.
                    if (2 * r > CornellValues::BOX) {
                        ASSERT_GE(h, r) << x << "," << y << "," << z;
                    }
                    // A band around the left wall's value holds the left wall alone.
                    if (h == CornellValues::LEFT_WALL) {
                        ++leftWallVoxels;
                        EXPECT_LE(x + 0.5, wallEnd) << x << "," << y << "," << z;
                    }
                    if (std::abs(r - CornellValues::LEFT_WALL) <= 10 && x + 0.5 > wallEnd)
                        ++rampedInLeftBandElsewhere;
                }
        EXPECT_GT(leftWallVoxels, 0);
        EXPECT_GT(rampedInLeftBandElsewhere, 0) << "the ramped box's shells the variant removes";

        // Lines crossing one material each: that material exactly where the
        // ramped box holds at least half its value, empty elsewhere.
        const int mid = n / 2;
        using P = std::array<int, 3>;
        auto expectLine = [&](int value, P start, P step, int count, bool roundsToHalf = false) {
            for (int i = 0; i < count; ++i) {
                const int x = start[0] + i * step[0];
                const int y = start[1] + i * step[1];
                const int z = start[2] + i * step[2];
                const int r = static_cast<int>(ramped.valueAt(x, y, z));
                // The sphere's coverage rounds: a value at half could be either.
                if (roundsToHalf && std::abs(2 * r - value) <= 1) continue;
                EXPECT_EQ(hard.valueAt(x, y, z), 2 * r >= value ? value : 0)
                    << value << " at " << x << "," << y << "," << z << ", ramped " << r;
            }
        };
        expectLine(CornellValues::LEFT_WALL, {0, mid, mid}, {1, 0, 0}, 8);
        expectLine(CornellValues::RIGHT_WALL, {n - 1, mid, mid}, {-1, 0, 0}, 8);
        expectLine(CornellValues::WHITE, {mid, n - 1, mid}, {0, -1, 0}, 8);  // ceiling
        expectLine(CornellValues::WHITE, {mid, mid, n - 1}, {0, 0, -1}, 8);  // back wall
        // Through the sphere's centre along z (0.34n, wall + 0.17n, 0.6n).
        const int reach = static_cast<int>(0.17 * n) + 3;
        expectLine(CornellValues::SPHERE,
                   {static_cast<int>(0.34 * n), static_cast<int>(wallEnd + 0.17 * n),
                    static_cast<int>(0.6 * n) - reach},
                   {0, 0, 1}, 2 * reach, true);
    }
}

TEST(DemoVolumes, GenerationIsFast) {
    for (const char* spec : {"demo:phantom", "demo:cornell", "demo:cornell-hard"}) {
        const auto t0 = std::chrono::steady_clock::now();
        auto v = makeDemoVolume(spec);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ASSERT_TRUE(v.ok()) << v.message();
        EXPECT_EQ(v->dims, glm::ivec3(128));
        std::printf("[ timing   ] %s 128^3: %.0f ms\n", spec, s * 1000.0);
#ifdef NDEBUG
        EXPECT_LT(s, 0.5);
#else
        EXPECT_LT(s, 2.0);  // unoptimised build
#endif
    }
}

TEST(DemoVolumes, SpecParsing) {
    auto small = makeDemoVolume("demo:phantom:16");
    ASSERT_TRUE(small.ok()) << small.message();
    EXPECT_EQ(small->dims, glm::ivec3(16));
    auto one = makeDemoVolume("demo:cornell:1");
    ASSERT_TRUE(one.ok()) << one.message();
    EXPECT_EQ(one->dims, glm::ivec3(1));
    auto hard = makeDemoVolume("demo:cornell-hard:24");
    ASSERT_TRUE(hard.ok()) << hard.message();
    EXPECT_EQ(hard->dims, glm::ivec3(24));
    EXPECT_EQ(hard->name, "cornell-box-hard");
    for (const char* bad : {"demo:phantom:0", "demo:phantom:513", "demo:phantom:12x",
                            "demo:phantom:", "demo:cornell:-4"}) {
        auto r = makeDemoVolume(bad);
        ASSERT_FALSE(r.ok()) << bad;
        EXPECT_NE(r.message().find("1..512"), std::string::npos) << r.message();
    }
    auto unknown = makeDemoVolume("demo:teapot");
    ASSERT_FALSE(unknown.ok());
    EXPECT_NE(unknown.message().find("demo:teapot"), std::string::npos) << unknown.message();
    EXPECT_NE(unknown.message().find("demo:phantom"), std::string::npos) << unknown.message();
    EXPECT_NE(unknown.message().find("demo:cornell"), std::string::npos) << unknown.message();
    EXPECT_NE(unknown.message().find("demo:cornell-hard"), std::string::npos) << unknown.message();
    EXPECT_FALSE(makeDemoVolume("phantom").ok());
}

}  // namespace
}  // namespace obscura
