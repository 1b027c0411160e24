// Built-in demo volumes: shape, values and speed.
#include "obscura/volume/DemoVolumes.h"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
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

TEST(DemoVolumes, GenerationIsFast) {
    for (const char* spec : {"demo:phantom", "demo:cornell"}) {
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
    EXPECT_FALSE(makeDemoVolume("phantom").ok());
}

}  // namespace
}  // namespace obscura
