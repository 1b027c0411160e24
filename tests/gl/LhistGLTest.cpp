// lhist (ropinski2008, docs/methods/lhist.md): the per-cluster E_env/O_env
// table against hand-computed sums, its normalisation against the real
// preprocessing, TF changes that rebuild the table only, colour bleeding and
// its disappearance with the TF on the volumetric Cornell box, isosurface
// AO in crevices, the Phong fallback while preprocessing runs, and a golden.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/TransferFunctionTexture.h"
#include "render/lhist/LhistAccess.h"
#include "render/lhist/LhistPreprocess.h"
#include "render/lhist/LhistStore.h"
#include "render/lhist/LhistTable.h"
#include "render/lhist/LocalHistograms.h"
#include "render/methods/LhistMethod.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::sharedRenderer;
using test::volumeFrom;

// Three clusters over four bins, a TF with known per-bin values: the table
// rows are the weighted sums of LhistTable.h, divided by the mass.
TEST(LhistGLTest, EnvironmentTableIsTheWeightedBinSums) {
    ClusteredHistograms h;
    h.dims = {1, 1, 1};
    h.bins = 4;
    h.clusters = 3;
    h.radius = 1;
    h.codebook = {0.5f, 0.0f,  0.0f,  0.0f,  // all in bin 0
                  0.0f, 0.25f, 0.25f, 0.0f,  // bins 1 and 2
                  0.1f, 0.0f,  0.0f,  0.4f};
    h.forwardIds = {1};
    h.backwardIds = {2};
    // 8 entries, 2 per bin: bin 0 transparent, bin 1 red (a 0.2 and 0.6:
    // mean a 0.4, mean a*rgb 0.4 red), bin 2 green opaque, bin 3 white 0.5.
    const std::vector<glm::vec4> tf = {{1, 1, 1, 0},    {1, 1, 1, 0},    {1, 0, 0, 0.2f},
                                       {1, 0, 0, 0.6f}, {0, 1, 0, 1.0f}, {0, 1, 0, 1.0f},
                                       {1, 1, 1, 0.5f}, {1, 1, 1, 0.5f}};
    const double mass = 0.5;
    const auto table = computeEnvironmentTable(h, tf, mass, {});
    ASSERT_EQ(table.size(), std::size_t{6});
    auto near = [](glm::vec4 a, glm::vec4 b) {
        return glm::all(glm::lessThan(glm::abs(a - b), glm::vec4(1e-6f)));
    };
    EXPECT_TRUE(near(table[0], glm::vec4(0.0f)));
    // 0.25 * (0.4, 0, 0, 0.4) + 0.25 * (0, 1, 0, 1), / 0.5
    EXPECT_TRUE(near(table[1], glm::vec4(0.2f, 0.5f, 0.0f, 0.7f)));
    // 0.4 * (0.5, 0.5, 0.5, 0.5) / 0.5
    EXPECT_TRUE(near(table[2], glm::vec4(0.4f, 0.4f, 0.4f, 0.4f)));
    for (int c = 0; c < 3; ++c) EXPECT_TRUE(near(table[3 + c], glm::vec4(0.0f)));  // no glow

    // Glow on bin 3 (centre 0.875): row 0 weighs its colour h_max (not its
    // occlusion), row 1 is it alone.
    const auto glowing = computeEnvironmentTable(h, tf, mass, {4.0f, 0.8f, 1.0f});
    EXPECT_TRUE(near(glowing[2], glm::vec4(1.6f, 1.6f, 1.6f, 0.4f)));
    EXPECT_TRUE(near(glowing[5], glm::vec4(0.4f)));
    EXPECT_TRUE(near(glowing[3], glm::vec4(0.0f)));
    EXPECT_TRUE(near(glowing[1], table[1]));

    // The texture holds the same values, row by row.
    auto texture = LhistTableTexture::build(h, tf, mass, {});
    std::vector<glm::vec4> read(6);
    glGetTextureImage(texture->texture().id(), 0, GL_RGBA, GL_FLOAT,
                      static_cast<GLsizei>(read.size() * sizeof(glm::vec4)), read.data());
    for (std::size_t i = 0; i < read.size(); ++i) EXPECT_TRUE(near(read[i], table[i])) << i;
    EXPECT_EQ(texture->memoryBytes(), std::size_t{6 * 16});
}

// The normalisation agrees with the preprocessing's: a voxel deep inside
// an opaque homogeneous block has a hemisphere mass of exactly
// fullHemisphereMass, so O_env = 1; on the block's face the open
// hemisphere holds only the half-weighted voxels of the face's own layer.
TEST(LhistGLTest, OpaqueInteriorIsFullyOccludedAndAFaceIsOpen) {
    // A slab z < 10 of value 200 in a 16^3 volume of 0.
    auto volume = volumeFrom({16, 16, 16}, [](int, int, int z) { return z < 10 ? 200.0 : 0.0; });
    LhistParameters parameters;
    parameters.radius = 2;
    parameters.clusters = 16;
    parameters.bins = 64;
    parameters.packedBins = 16;
    auto result = computeClusteredHistograms(*volume, parameters, {}, nullptr);
    ASSERT_TRUE(result) << result.message();
    const ClusteredHistograms& h = **result;
    const double mass = fullHemisphereMass(2, volume->spacing);
    const auto tf = TransferFunction::fromPoints({{0.0, glm::vec4(1.0f, 1.0f, 1.0f, 0.0f)},
                                                  {0.5, glm::vec4(1.0f, 1.0f, 1.0f, 0.0f)},
                                                  {0.51, glm::vec4(1.0f)},
                                                  {1.0, glm::vec4(1.0f)}});
    ASSERT_TRUE(tf);
    const auto table = computeEnvironmentTable(h, tf->bake(TF_TABLE_SIZE, 1.0), mass, {});
    auto at = [&](int x, int y, int z) { return static_cast<std::size_t>((z * 16 + y) * 16 + x); };
    // Interior (z = 5, 3+ voxels from every face of the slab and volume).
    EXPECT_NEAR(table[h.forwardIds[at(8, 8, 5)]].a, 1.0, 0.02);
    EXPECT_NEAR(table[h.backwardIds[at(8, 8, 5)]].a, 1.0, 0.02);
    // The last slab layer z = 9: the gradient points into the slab (-z), so
    // the backward hemisphere is the open side: only the half-weighted plane
    // voxels of its own layer are opaque there.
    double plane = 0.0;
    double total = 0.0;
    for (const SphereOffset& o : sphereOffsets(2, volume->spacing)) {
        total += o.weight;
        if (o.step.z == 0) plane += o.weight;
    }
    const float open = table[h.backwardIds[at(8, 8, 9)]].a;
    const float inside = table[h.forwardIds[at(8, 8, 9)]].a;
    EXPECT_NEAR(open, plane / total, 0.02);  // 7 / 16.17 for r = 2
    EXPECT_NEAR(inside, 1.0, 0.02);          // the slab below and the same plane voxels
}

Scene smallScene(std::shared_ptr<const Volume> volume, int size = 48) {
    Scene scene = makeScene(std::move(volume), "generic", "lhist", size);
    setParameter(scene, "radius=2");
    setParameter(scene, "clusters=16");
    return scene;
}

TEST(LhistGLTest, TransferFunctionChangeRebuildsOnlyTheTable) {
    auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(32));
    Scene scene = smallScene(volume);
    const Frame first = renderOk(scene);
    ASSERT_NE(first.stats.find("lhistTableMs"), first.stats.end());

    const LhistParameters parameters = LhistMethod::preprocessingParameters(scene.parameters);
    const std::string idsKey = LhistMethod::clusterIdsKey(scene, parameters);
    const auto ids = sharedRenderer().cache().lookup(idsKey);
    ASSERT_NE(ids, nullptr);
    auto preprocessed = [&] {
        ProgramCache programs;
        RenderContext context(scene, sharedRenderer().cache(), programs);
        auto available = lhistPreprocessing(context, parameters);
        EXPECT_TRUE(available && available->ready);
        return available ? available->ready : nullptr;
    };
    const auto histograms = preprocessed();
    ASSERT_NE(histograms, nullptr);

    scene.transferFunction = test::stepTf(0.5f, glm::vec3(1.0f, 0.6f, 0.2f));
    const Frame second = renderOk(scene);
    EXPECT_EQ(sharedRenderer().cache().lookup(idsKey), ids);  // same id texture object
    EXPECT_EQ(preprocessed(), histograms);                    // no preprocessing rerun
    EXPECT_GT(compareFrames(first, second).meanAbs, 1.0);

    // Reported structures: ids 4 B/voxel, table 2 rows x 16 clusters x 16 B.
    bool idsReported = false;
    bool tableReported = false;
    for (const StructureUse& use : second.structures) {
        if (use.key == idsKey) {
            idsReported = true;
            EXPECT_EQ(use.bytes, std::size_t{32} * 32 * 32 * 4);
        }
        if (structureKind(use.key) == "lhist-table") {
            tableReported = true;
            EXPECT_EQ(use.bytes, std::size_t{2} * histograms->clusters * 16);
        }
    }
    EXPECT_TRUE(idsReported);
    EXPECT_TRUE(tableReported);
}

// ---- The volumetric Cornell box (DemoVolumes: left wall 60, right 120,
// back wall, floor and ceiling 180, sphere 230, box 250, 2.5-voxel walls).
// Every object's edge ramps from 0 to its value, so a TF band at a lower
// value paints a thin shell on every brighter object; the TFs below colour
// only values whose ramps cross no other band where it is measured.

std::shared_ptr<const Volume> cornell() {
    static const auto volume = std::make_shared<const Volume>(makeCornellBox(64));
    return volume;
}

// Opaque bands 8 data values wide (ramps of 2) around the given values.
TransferFunction bands(const Volume& volume, const std::vector<std::pair<int, glm::vec3>>& list) {
    const ValueRange range = volume.valueRange();
    auto f = [&](double v) {
        return std::clamp((v - range.min) / (range.max - range.min), 0.0, 1.0);
    };
    std::vector<TfPoint> points = {{0.0, glm::vec4(0.0f)}};
    for (const auto& [value, rgb] : list) {
        points.push_back({f(value - 6.0), glm::vec4(rgb, 0.0f)});
        points.push_back({f(value - 4.0), glm::vec4(rgb, 1.0f)});
        points.push_back({f(value + 4.0), glm::vec4(rgb, 1.0f)});
        points.push_back({f(value + 6.0), glm::vec4(rgb, 0.0f)});
    }
    points.push_back({1.0, glm::vec4(0.0f)});
    auto tf = TransferFunction::fromPoints(points);
    EXPECT_TRUE(tf) << tf.message();
    return tf ? *tf : TransferFunction();
}

const glm::vec3 WHITE(0.9f);
const glm::vec3 RED(0.9f, 0.1f, 0.1f);
const glm::vec3 BLUE(0.2f, 0.4f, 0.95f);

Scene cornellScene() {
    Scene scene = makeScene(cornell(), "generic", "lhist", 64);
    setParameter(scene, "radius=6");
    setParameter(scene, "clusters=256");
    setParameter(scene, "specular=0");
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 64.0f;
    scene.camera.target = glm::vec3(0.0f);
    return scene;
}

struct PixelMean {
    glm::dvec3 rgb{0.0};
    int count = 0;
};

PixelMean meanOver(const Frame& frame, const std::function<bool(int, int)>& select) {
    PixelMean m;
    for (int y = 0; y < frame.height; ++y)
        for (int x = 0; x < frame.width; ++x) {
            if (!select(x, y)) continue;
            const std::size_t i = (static_cast<std::size_t>(y) * frame.width + x) * 4;
            m.rgb += glm::dvec3(frame.rgba[i], frame.rgba[i + 1], frame.rgba[i + 2]);
            ++m.count;
        }
    if (m.count > 0) m.rgb /= m.count;
    return m;
}

// The left wall (value 60) seen from +x through the clipped-away right
// half, white; back wall, floor and ceiling (180) red. Pixel column c
// shows z = 63.5 - c (voxels), row r shows y = 63.5 - r. The wall within 1-4
// voxels of the back wall's face (z = 61.5) against its middle (z 28-38),
// both at y 30-50 (8+ voxels from floor, ceiling and the sphere's top).
struct WallTint {
    double nearRed = 0.0;  // mean R - G next to the back wall
    double middle = 0.0;
    double nearLuminance = 0.0;
    double middleLuminance = 0.0;
};

WallTint leftWallTint(const Frame& frame) {
    auto rows = [](int y) { return y >= 14 && y <= 33; };
    const PixelMean nearBack =
        meanOver(frame, [&](int x, int y) { return x >= 3 && x <= 6 && rows(y); });
    const PixelMean middle =
        meanOver(frame, [&](int x, int y) { return x >= 26 && x <= 36 && rows(y); });
    auto luminance = [](glm::dvec3 c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; };
    return {nearBack.rgb.r - nearBack.rgb.g, middle.rgb.r - middle.rgb.g, luminance(nearBack.rgb),
            luminance(middle.rgb)};
}

Scene leftWallScene(bool redWalls) {
    Scene scene = cornellScene();
    std::vector<std::pair<int, glm::vec3>> list = {{CornellValues::LEFT_WALL, WHITE}};
    if (redWalls) list.push_back({CornellValues::WHITE, RED});
    scene.transferFunction = bands(*scene.volume, list);
    scene.camera.eye = glm::vec3(200.0f, 0.0f, 0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.settings.clipMax = glm::vec3(0.5f, 1.0f, 1.0f);
    return scene;
}

TEST(LhistGLTest, WhiteWallNextToARedWallTurnsRedUntilTheTfRemovesIt) {
    const Frame red = renderOk(leftWallScene(true));
    const WallTint withRed = leftWallTint(red);
    std::printf("left wall: R-G near the red wall %.1f, middle %.1f; luminance %.1f, %.1f\n",
                withRed.nearRed, withRed.middle, withRed.nearLuminance, withRed.middleLuminance);
    test::writePng("lhist_cornell_left_wall.png", red);
    EXPECT_GT(withRed.middleLuminance, 100.0);  // the white wall is what is measured
    EXPECT_GT(withRed.nearRed - withRed.middle, 6.0)
        << "near " << withRed.nearRed << " middle " << withRed.middle;

    // No bleeding: the tint is gone (the darkening stays).
    Scene noBleeding = leftWallScene(true);
    setParameter(noBleeding, "bleeding=0");
    const WallTint occlusionOnly = leftWallTint(renderOk(noBleeding));
    EXPECT_NEAR(occlusionOnly.nearRed - occlusionOnly.middle, 0.0, 1.5);

    // The TF makes the red walls transparent: same preprocessing, no tint,
    // and the wall next to the (now absent) back wall no darker.
    const WallTint withoutRed = leftWallTint(renderOk(leftWallScene(false)));
    EXPECT_NEAR(withoutRed.nearRed - withoutRed.middle, 0.0, 1.5);
    EXPECT_GT(withoutRed.nearLuminance, withRed.nearLuminance + 5.0);
    EXPECT_NEAR(withoutRed.nearLuminance, withoutRed.middleLuminance, 6.0);
}

// The floor (180, white) seen from the front at 30 degrees elevation with
// the sphere (230) blue, walls and box transparent: floor points 4-8
// voxels in front of the sphere's contact point (under its overhang, 0.8-3.5
// voxels below it, visible past it from this angle) against open floor 12-14
// voxels from the open face (no wall, box or sphere within 2r).
struct FloorShade {
    glm::dvec3 underSphere{0.0};
    glm::dvec3 open{0.0};
};

// Orthographic pixel of a point given in voxel coordinates (voxel i spans
// [i, i + 1]), 1 mm per pixel, 1 mm voxels, volume centred at the origin.
glm::ivec2 pixelOf(const Scene& scene, glm::dvec3 voxel) {
    const glm::vec3 world = glm::vec3(voxel) - glm::vec3(scene.volume->dims) * 0.5f;
    const glm::vec3 d = world - scene.camera.target;
    const float half = static_cast<float>(scene.viewport.x) * 0.5f;
    return {static_cast<int>(std::floor(half + glm::dot(d, scene.camera.right()))),
            static_cast<int>(std::floor(half - glm::dot(d, scene.camera.trueUp())))};
}

FloorShade floorNearSphere(const Frame& frame, const Scene& scene) {
    const double n = 64.0;
    const double floorY = std::max(2.0, n / 32.0) + 0.5;
    const double sphereX = 0.34 * n;
    const double sphereZ = 0.60 * n;
    auto patch = [&](double z0, double z1) {
        std::vector<glm::ivec2> pixels;
        for (double z = z0; z <= z1; z += 0.5)
            for (double x = sphereX - 1.5; x <= sphereX + 1.5; x += 0.5)
                pixels.push_back(pixelOf(scene, {x, floorY, z}));
        return meanOver(frame, [&](int x, int y) {
            return std::find(pixels.begin(), pixels.end(), glm::ivec2(x, y)) != pixels.end();
        });
    };
    return {patch(sphereZ - 8.0, sphereZ - 4.0).rgb, patch(12.0, 14.0).rgb};
}

Scene floorScene(bool sphere) {
    Scene scene = cornellScene();
    std::vector<std::pair<int, glm::vec3>> list = {{CornellValues::WHITE, WHITE}};
    if (sphere) list.push_back({CornellValues::SPHERE, BLUE});
    scene.transferFunction = bands(*scene.volume, list);
    scene.viewport = {96, 96};
    scene.camera.orthoHeight = 96.0f;
    scene.camera.eye = 200.0f * glm::vec3(0.0f, 0.5f, -0.8660254f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    return scene;
}

TEST(LhistGLTest, SphereOcclusionAndBleedingVanishWhenTheTfRemovesTheSphere) {
    const Scene withScene = floorScene(true);
    const Frame with = renderOk(withScene);
    test::writePng("lhist_cornell_floor_sphere.png", with);
    const FloorShade shaded = floorNearSphere(with, withScene);
    std::printf("floor under the sphere %.1f %.1f %.1f, open %.1f %.1f %.1f\n",
                shaded.underSphere.r, shaded.underSphere.g, shaded.underSphere.b, shaded.open.r,
                shaded.open.g, shaded.open.b);
    // Darker and bluer under the sphere than on open floor.
    EXPECT_LT(shaded.underSphere.g, shaded.open.g - 8.0);
    EXPECT_GT(shaded.underSphere.b - shaded.underSphere.r, shaded.open.b - shaded.open.r + 4.0);

    const Scene withoutScene = floorScene(false);
    const FloorShade without = floorNearSphere(renderOk(withoutScene), withoutScene);
    EXPECT_NEAR(without.underSphere.g, without.open.g, 3.0);
    EXPECT_NEAR(without.underSphere.b - without.underSphere.r, without.open.b - without.open.r,
                1.5);
}

// The hard-edged box (demo:cornell-hard) seen from the open front with
// only the left wall's band (60) opaque. The ramped box has a layer of
// voxels at exactly 60 on the right wall (half of 120) and ramp values near
// 60 on every brighter object, which the band paints as shells; the hard
// box has none, but trilinear sampling still passes through 60 between air
// and every brighter material, so thinner shells (speckles under jitter)
// remain: fewer lit pixels outside the left wall, not none.
TEST(LhistGLTest, HardCornellThinsTheShellsOfANarrowBand) {
    auto frontView = [](std::shared_ptr<const Volume> volume) {
        Scene scene = makeScene(volume, "generic", "lhist", 64);
        setParameter(scene, "radius=3");
        setParameter(scene, "clusters=64");
        scene.transferFunction = bands(*volume, {{CornellValues::LEFT_WALL, WHITE}});
        scene.camera.projection = Projection::Orthographic;
        scene.camera.orthoHeight = 64.0f;
        scene.camera.target = glm::vec3(0.0f);
        scene.camera.eye = glm::vec3(0.0f, 0.0f, -200.0f);
        scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
        return scene;
    };
    const Scene hardScene = frontView(std::make_shared<const Volume>(makeHardCornellBox(64)));
    const int a = pixelOf(hardScene, {0.0, 32.0, 0.0}).x;
    const int b = pixelOf(hardScene, {3.0, 32.0, 0.0}).x;
    const int left = std::min(a, b) - 1;
    const int right = std::max(a, b) + 1;
    auto outsideWall = [&](const Frame& f) {
        int n = 0;
        for (int y = 0; y < f.height; ++y)
            for (int x = 0; x < f.width; ++x) {
                if (x >= left && x <= right) continue;
                const std::size_t i = (static_cast<std::size_t>(y) * f.width + x) * 4;
                n += std::max({f.rgba[i], f.rgba[i + 1], f.rgba[i + 2]}) > 2 ? 1 : 0;
            }
        return n;
    };
    const Frame hard = renderOk(hardScene);
    test::writePng("lhist_cornell_hard_left_band.png", hard);
    const Frame ramped = renderOk(frontView(cornell()));
    test::writePng("lhist_cornell_ramped_left_band.png", ramped);
    const int hardOutside = outsideWall(hard);
    const int rampedOutside = outsideWall(ramped);
    std::printf("left-wall band: pixels outside the wall hard %d, ramped %d; wall columns %d-%d\n",
                hardOutside, rampedOutside, left, right);
    EXPECT_GT(countForeground(hard) - hardOutside, 2 * 64) << "the left wall itself must show";
    EXPECT_GT(rampedOutside, 500) << "the ramped box's shells";
    // Measured 604 vs 1076 (0.56).
    EXPECT_LT(hardOutside, 0.75 * rampedOutside) << hardOutside << " vs " << rampedOutside;
}

// Isosurface mode, ambient term only: the left wall darkens in the crevice
// against the back wall and keeps its flat-face value in the middle.
TEST(LhistGLTest, IsosurfaceModeDarkensTheCrevice) {
    Scene scene = leftWallScene(true);
    setParameter(scene, "mode=isosurface");
    setParameter(scene, "ambient=1");
    setParameter(scene, "diffuse=0");
    const WallTint iso = leftWallTint(renderOk(scene));
    std::printf("isosurface: crevice %.1f, face %.1f\n", iso.nearLuminance, iso.middleLuminance);
    EXPECT_LT(iso.nearLuminance, iso.middleLuminance - 10.0)
        << iso.nearLuminance << " vs " << iso.middleLuminance;
    EXPECT_NEAR(iso.nearRed - iso.middle, 0.0, 1.5);  // no bleeding in isosurface mode

    // O_env at the hit itself (offset 0, the paper): the flat face carries
    // its own layer's occlusion (0.21 of the open hemisphere at r = 6).
    setParameter(scene, "offset=0");
    const WallTint atHit = leftWallTint(renderOk(scene));
    EXPECT_LT(atHit.middleLuminance, iso.middleLuminance - 20.0)
        << atHit.middleLuminance << " vs " << iso.middleLuminance;
    setParameter(scene, "offset=1");

    // Occlusion strength 0 leaves the emission image: crevice = face.
    setParameter(scene, "occlusion=0");
    const WallTint flat = leftWallTint(renderOk(scene));
    EXPECT_NEAR(flat.nearLuminance, flat.middleLuminance, 2.0);
}

// A small opaque cube on black: with glow on its value, the transparent
// voxels around it take opacity from their environment's glow and the
// cube's colour, a halo beyond its silhouette; without glow it is black.
Scene cubeScene() {
    auto volume = test::shapeVolume({32, 32, 32}, [](int x, int y, int z) {
        return x >= 12 && x < 20 && y >= 12 && y < 20 && z >= 12 && z < 20;
    });
    Scene scene = makeScene(volume, "generic", "lhist", 64);
    setParameter(scene, "radius=3");
    setParameter(scene, "clusters=16");
    scene.transferFunction = test::stepTf(1.0f, glm::vec3(0.2f, 0.9f, 0.3f));
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 32.0f;
    return scene;
}

TEST(LhistGLTest, GlowLightsUpTheTransparentSurroundings) {
    Scene scene = cubeScene();
    // Pixels (2 px per voxel) 1-2 voxels outside the cube's silhouette (x 12-20).
    auto halo = [](const Frame& f) {
        return meanOver(f, [](int x, int y) { return (x >= 19 && x <= 22) && y >= 28 && y <= 36; });
    };
    const PixelMean off = halo(renderOk(scene));
    EXPECT_LT(off.rgb.g, 1.0);
    setParameter(scene, "glow=8");
    setParameter(scene, "glowLow=0.9");
    setParameter(scene, "glowHigh=1");
    const PixelMean on = halo(renderOk(scene));
    EXPECT_GT(on.rgb.g, 20.0);
    EXPECT_GT(on.rgb.g, 2.0 * on.rgb.r);  // the cube's green
}

// Backlit homogeneous medium: forward scattering (g > 0) brightens the
// cube's interior pixels, where the gradient is zero; isotropic g = 0 is
// the Lambert-free (1 - O) of the other pixels.
TEST(LhistGLTest, PhaseFunctionBrightensABacklitHomogeneousMedium) {
    Scene scene = cubeScene();
    scene.transferFunction = test::stepTf(0.05f);
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::vec3(0.0f, 0.0f, 1.0f);  // towards the camera
    auto centre = [](const Frame& f) {
        return meanOver(f, [](int x, int y) { return x >= 29 && x <= 34 && y >= 29 && y <= 34; });
    };
    const PixelMean isotropic = centre(renderOk(scene));
    setParameter(scene, "phaseG=0.5");
    const PixelMean forward = centre(renderOk(scene));
    EXPECT_GT(forward.rgb.g, 1.5 * isotropic.rgb.g) << forward.rgb.g << " vs " << isotropic.rgb.g;
    setParameter(scene, "phaseG=-0.5");
    const PixelMean backward = centre(renderOk(scene));
    EXPECT_LT(backward.rgb.g, 0.8 * isotropic.rgb.g);
}

// A background store: the first frame is Phong (the fallback) and names
// the task; once the task is done, lhist.
TEST(LhistGLTest, PendingPreprocessingDrawsPhong) {
    BackgroundServiceOptions options;
    options.background = true;
    options.cacheDirectories["lhist"] = std::filesystem::path();  // memory only
    sharedRenderer().setBackgroundServices(BackgroundServices::create(options));
    auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(24));
    Scene scene = smallScene(volume, 32);
    setParameter(scene, "radius=3");  // a key no other test computed
    setParameter(scene, "ambient=1");
    setParameter(scene, "diffuse=0");
    scene.transferFunction = test::stepTf(1.0f);
    auto pending = sharedRenderer().render(scene);
    ASSERT_TRUE(pending) << pending.message();

    Scene phong = scene;
    phong.method = "phong";
    phong.parameters = {};
    setParameter(phong, "ambient=1");
    setParameter(phong, "diffuse=0");
    const Frame plain = renderOk(phong);
    ASSERT_TRUE(pending->pendingTask.has_value());
    ASSERT_NE(pending->pendingTask->source, nullptr);
    EXPECT_EQ(pending->pendingTask->source->taskKind(), "lhist preprocessing");
    EXPECT_NE(pending->pendingTask->taskId, 0u);
    EXPECT_LE(compareFrames(*pending, plain).meanAbs, 0.01);

    Result<Frame> done = makeError("not rendered");
    for (int i = 0; i < 600; ++i) {
        done = sharedRenderer().render(scene);
        ASSERT_TRUE(done) << done.message();
        if (!done->pendingTask) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    sharedRenderer().setBackgroundServices(nullptr);
    ASSERT_FALSE(done->pendingTask.has_value());
    EXPECT_GT(compareFrames(*done, plain).meanAbs, 0.5);
}

TEST(LhistGLTest, BadPreprocessingParametersFailCleanly) {
    Scene scene = smallScene(std::make_shared<const Volume>(makeSheppLoganPhantom(16)));
    const RenderMethod* method = sharedRenderer().findMethod("lhist");
    ASSERT_NE(method, nullptr);
    EXPECT_FALSE(scene.parameters.setFromString(method->parameters(), "radius=0"));
    EXPECT_FALSE(scene.parameters.setFromString(method->parameters(), "clusters=70000"));
}

TEST(LhistGLTest, PhantomMatchesGolden) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(40)), "generic", "lhist");
    setParameter(scene, "radius=3");
    setParameter(scene, "clusters=64");
    EXPECT_EQ(checkGolden("phantom_lhist", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
