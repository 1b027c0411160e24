// vao and vct (birger2012, docs/methods/vao.md): visibility on analytic
// scenes against closed forms and reference-ao, vct against vao, structure
// reuse across camera moves, empty-space skipping that changes nothing,
// the bilateral blur at a depth edge, and goldens.
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/ShaderBindings.h"
#include "render/ao/AoScreenBuffers.h"
#include "render/ao/BilateralBlur.h"
#include "render/ao/OpacityVolumeLevel.h"
#include "render/ao/VolumeAoPass.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::shapeVolume;
using test::sharedRenderer;
using test::stepTf;

// Looking down -z, orthographic, one pixel per voxel at 64 px.
Scene topScene(std::shared_ptr<const Volume> volume, const std::string& method) {
    return test::topDownScene(std::move(volume), method, stepTf(1.0f));
}

// Mean visibility (red / 255) of image column x over rows [8, 56).
double columnVisibility(const Frame& frame, int x) {
    double sum = 0.0;
    for (int y = 8; y < 56; ++y)
        sum += frame.rgba[(static_cast<std::size_t>(y) * frame.width + x) * 4];
    return sum / (48.0 * 255.0);
}

// A floor z < 24 with an opaque wall x >= 40 on it (the wall face at
// x = 40 mm under trilinear filtering; pixel i is centred at x = i + 0.5).
std::shared_ptr<const Volume> floorAndWall() {
    return shapeVolume({64, 64, 64}, [](int x, int, int z) { return z < 24 || x >= 40; });
}

// For a floor point at distance d from an opaque wall, a direction uniform
// over the upper hemisphere is blocked within R when w.x > d / R; w.x is
// uniform on [-1, 1] over the hemisphere, so V(d) = (1 + d / R) / 2 (d < R)
// and 1 beyond R: 1/2 in the crease, 1 on the open floor.
double creaseVisibility(double d, double radius) {
    return d >= radius ? 1.0 : 0.5 * (1.0 + d / radius);
}

// A fine primary step puts the first hit within 0.1 voxel of the face.
Scene aoScene(const std::string& method) {
    Scene scene = topScene(floorAndWall(), method);
    scene.settings.stepVoxels = 0.1f;
    setParameter(scene, "output=ao");
    setParameter(scene, "blurRadius=0");
    setParameter(scene, "distance=12");
    setParameter(scene, "offset=1");  // leave the own voxel of the opaque floor
    return scene;
}

TEST(VaoGLTest, FloorByAWallMatchesTheClosedForm) {
    Scene scene = aoScene("vao");
    setParameter(scene, "rays=64");
    setParameter(scene, "steps=24");
    const Frame vao = renderOk(scene);
    // Open floor (d = 19.5 > R) and towards the crease (d = 9.5, 5.5, 2.5).
    for (int x : {20, 30, 34, 37}) {
        const double d = 40.0 - (x + 0.5);
        // Tolerance 0.06: quadrature of 64 rays x 24 steps, and the origin
        // one voxel above the floor sees the wall's interpolated face.
        EXPECT_NEAR(columnVisibility(vao, x), creaseVisibility(d, 12.0), 0.06) << "column " << x;
    }
    EXPECT_LT(columnVisibility(vao, 37), columnVisibility(vao, 30) - 0.1);
}

// Eq. 3's attenuation tau(s) = 1 - s / R: a direction with w.x = u > d / R
// meets the wall at s = d / u and loses tau of its light, so
// V(d) = 1 - 1/2 int_{k}^{1} (1 - k / u) du = 1 - (1 - k + k ln k) / 2 with
// k = d / R: 1/2 in the crease as without tau, and lighter away from it.
double attenuatedCreaseVisibility(double d, double radius) {
    const double k = d / radius;
    return k >= 1.0 ? 1.0 : 1.0 - 0.5 * (1.0 - k + k * std::log(k));
}

TEST(VaoGLTest, FloorByAWallWithDistanceAttenuationMatchesTheClosedForm) {
    Scene scene = aoScene("vao");
    setParameter(scene, "rays=64");
    setParameter(scene, "steps=24");
    setParameter(scene, "attenuation=linear");
    const Frame vao = renderOk(scene);
    for (int x : {20, 30, 34, 37}) {
        const double d = 40.0 - (x + 0.5);
        EXPECT_NEAR(columnVisibility(vao, x), attenuatedCreaseVisibility(d, 12.0), 0.06)
            << "column " << x;
    }
    // At d = 5.5 tau lifts the visibility from 0.73 to 0.90.
    setParameter(scene, "attenuation=none");
    const Frame plain = renderOk(scene);
    EXPECT_GT(columnVisibility(vao, 34), columnVisibility(plain, 34) + 0.1);
}

// reference-ao integrates from the shaded point itself: with offset 0 vao
// estimates the same integral. On a semi-transparent floor and wall (tau
// 0.5 per voxel) both are well defined; they differ by interpolating
// opacity (vao) instead of the scalar (reference) and by the quadrature.
TEST(VaoGLTest, OffsetZeroMatchesReferenceAoOnASemiTransparentScene) {
    Scene scene = aoScene("vao");
    scene.transferFunction = stepTf(0.5f);
    scene.settings.stepVoxels = 0.25f;
    setParameter(scene, "rays=64");
    setParameter(scene, "steps=48");
    setParameter(scene, "offset=0");
    const Frame vao = renderOk(scene);

    Scene reference = topScene(floorAndWall(), "reference-ao");
    reference.transferFunction = stepTf(0.5f);
    reference.settings.stepVoxels = 0.25f;
    setParameter(reference, "output=ao");
    setParameter(reference, "domain=hemisphere");
    setParameter(reference, "radius=12");
    setParameter(reference, "samplesPerFrame=32");
    Frame ref;
    for (int i = 0; i < 4; ++i) ref = renderOk(reference);  // 128 directions per pixel
    for (int x : {20, 30, 34, 37})
        EXPECT_NEAR(columnVisibility(vao, x), columnVisibility(ref, x), 0.05) << "column " << x;
    EXPECT_LT(columnVisibility(vao, 37), columnVisibility(vao, 20) - 0.05);
}

TEST(VaoGLTest, VctIsCloseToVaoOnTheSameScene) {
    Scene rays = aoScene("vao");
    setParameter(rays, "rays=64");
    setParameter(rays, "steps=24");
    const Frame vao = renderOk(rays);
    const Frame vct = renderOk(aoScene("vct"));
    for (int x : {20, 30, 34}) {
        // Tolerance 0.12: 6 cones of 60 degrees over mip-averaged opacity
        // are a coarse quadrature of the same integral.
        EXPECT_NEAR(columnVisibility(vct, x), columnVisibility(vao, x), 0.12) << "column " << x;
    }
    // 2.5 voxels from the wall the cones over-occlude (their mip footprint
    // averages the wall's face into samples the rays pass beside): 0.2.
    EXPECT_NEAR(columnVisibility(vct, 37), columnVisibility(vao, 37), 0.2);
    EXPECT_LT(columnVisibility(vct, 37), columnVisibility(vct, 20) - 0.1);
}

std::string opacityKey(const Scene& scene, int factor, bool mips) {
    return volumeAoOpacityKey(scene, factor, mips);
}

// resolution=auto (the default): full, unless the volume would pass a
// quarter of the GPU budget; then the finest factor that fits.
TEST(VaoLevel, FactorFitsTheBudget) {
    const glm::ivec3 dims(256);
    constexpr std::size_t MIB = std::size_t{1} << 20;
    EXPECT_EQ(opacityVolumeBytes(dims, 1, false), 32.0 * MIB);  // R16F
    EXPECT_EQ(opacityVolumeFactor(dims, 1024 * MIB, false), 1);
    EXPECT_EQ(opacityVolumeFactor(dims, 128 * MIB, false), 1);  // 32 MiB of 32
    // With mips (8/7) 128 MiB no longer holds it whole.
    EXPECT_EQ(opacityVolumeFactor(dims, 128 * MIB, true), 2);
    EXPECT_EQ(opacityVolumeFactor(dims, 64 * MIB, false), 2);  // 4 MiB of 16
    EXPECT_EQ(opacityVolumeFactor(dims, 1 * MIB, false), 4);   // never past 4
    // Edges that 2 or 4 do not divide round up, as the texture does.
    EXPECT_EQ(opacityVolumeBytes(glm::ivec3(5, 6, 7), 2, false), 3.0 * 3.0 * 4.0 * 2.0);
}

// Under a budget too small for the full opacity volume, auto builds the
// finest that fits and says so; a fixed resolution ignores the budget.
TEST(VaoGLTest, AutoResolutionFitsTheBudget) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(48)), "generic", "vao");
    StructureCache& cache = sharedRenderer().cache();
    EXPECT_EQ(renderOk(scene).stats.at("opacityVolumeFactor"), 1.0);
    const std::size_t budget = cache.budgetBytes();
    cache.setBudgetBytes(512 * 1024);  // a quarter: 128 KiB, under 48^3 x 2 B = 216 KiB
    const Frame tight = renderOk(scene);
    setParameter(scene, "resolution=full");
    const Frame fixed = renderOk(scene);
    cache.setBudgetBytes(budget);
    EXPECT_EQ(tight.stats.at("opacityVolumeFactor"), 2.0);
    EXPECT_EQ(tight.stats.at("opacityVolumeBytes"), 24.0 * 24 * 24 * 2);
    EXPECT_EQ(fixed.stats.at("opacityVolumeFactor"), 1.0);
}

TEST(VaoGLTest, TransferFunctionChangeRebuildsTheOpacityVolumeAndACameraMoveDoesNot) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(48)), "generic", "vao");
    const Frame first = renderOk(scene);
    const auto volume = sharedRenderer().cache().lookup(opacityKey(scene, 1, false));
    ASSERT_NE(volume, nullptr);
    EXPECT_EQ(volume->memoryBytes(), std::size_t{48} * 48 * 48 * 2);  // R16F
    EXPECT_NE(first.stats.find("opacityVolumeBuildMs"), first.stats.end());

    const std::uint64_t builds = sharedRenderer().cache().builds();
    scene.camera.eye = glm::vec3(40.0f, 60.0f, -80.0f);
    const Frame moved = renderOk(scene);
    EXPECT_EQ(sharedRenderer().cache().lookup(opacityKey(scene, 1, false)), volume);
    EXPECT_GT(compareFrames(first, moved).meanAbs, 1.0);
    // Only the per-viewport scratch may be re-inserted; no new structure.
    EXPECT_EQ(sharedRenderer().cache().builds(), builds);

    scene.transferFunction = stepTf(0.6f);
    renderOk(scene);
    const auto rebuilt = sharedRenderer().cache().lookup(opacityKey(scene, 1, false));
    ASSERT_NE(rebuilt, nullptr);
    EXPECT_NE(rebuilt, volume);

    // Half resolution: an eighth of the memory; vct adds the mip pyramid.
    setParameter(scene, "resolution=half");
    renderOk(scene);
    const auto half = sharedRenderer().cache().lookup(opacityKey(scene, 2, false));
    ASSERT_NE(half, nullptr);
    EXPECT_EQ(half->memoryBytes(), std::size_t{24} * 24 * 24 * 2);
    scene.method = "vct";
    scene.parameters = {};
    renderOk(scene);
    const auto mips = sharedRenderer().cache().lookup(opacityKey(scene, 1, true));
    ASSERT_NE(mips, nullptr);
    EXPECT_GT(mips->memoryBytes(), std::size_t{48} * 48 * 48 * 2);
    EXPECT_LT(mips->memoryBytes(), std::size_t{48} * 48 * 48 * 2 * 8 / 7 + 64);
}

// Same image, fewer samples: the AO rays' empty-brick leaps drop only
// samples of zero opacity (counted with countSamples).
TEST(VaoGLTest, EmptySpaceSkippingOfAoRaysChangesNothingButTheWork) {
    auto floaters = makeDemoVolume("demo:floaters:64");
    ASSERT_TRUE(floaters) << floaters.message();
    Scene scene = makeScene(std::make_shared<const Volume>(std::move(*floaters)), "generic", "vao");
    scene.camera = *Camera::parse("orbit:180,0,2.2", scene.boundingRadius());
    setParameter(scene, "blurRadius=0");
    setParameter(scene, "countSamples=true");
    setParameter(scene, "distance=32");
    setParameter(scene, "steps=32");
    setParameter(scene, "skipEmpty=true");
    const Frame skipping = renderOk(scene);
    setParameter(scene, "skipEmpty=false");
    const Frame dense = renderOk(scene);
    const test::ImageDifference d = compareFrames(skipping, dense, 2);
    EXPECT_LT(d.meanAbs, 0.05);
    EXPECT_EQ(d.fractionOver, 0.0);

    const double hits = skipping.stats.at("aoHitPixels");
    EXPECT_EQ(hits, dense.stats.at("aoHitPixels"));
    EXPECT_GT(hits, 500.0);
    EXPECT_EQ(dense.stats.at("aoLookups"), 0.0);
    const double denseWork = dense.stats.at("aoFetches");
    const double skipWork = skipping.stats.at("aoFetches") + skipping.stats.at("aoLookups");
    std::printf(
        "AO work per shaded pixel: dense %.1f fetches, skipping %.1f fetches + %.1f "
        "lookups (%.2fx fewer)\n",
        denseWork / hits, skipping.stats.at("aoFetches") / hits,
        skipping.stats.at("aoLookups") / hits, denseWork / skipWork);
    EXPECT_LT(skipWork, 0.9 * denseWork);
}

// Unit level: a depth step with different AO either side keeps both sides
// under the blur; without the step the same values are mixed.
TEST(VaoGLTest, BilateralBlurPreservesADepthEdge) {
    constexpr int W = 16;
    constexpr int H = 8;
    auto input = [&](float rightDepth) {
        std::vector<float> texels(static_cast<std::size_t>(W) * H * 4);
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                float* t = &texels[(static_cast<std::size_t>(y) * W + x) * 4];
                const bool right = x >= W / 2;
                t[0] = right ? 0.9f : 0.2f;         // visibility
                t[1] = right ? rightDepth : 10.0f;  // first-hit depth, mm
                t[2] = 1.0f;                        // alpha
                t[3] = 1.0f;                        // hit
            }
        GlTexture texture = createAoBufferTexture(W, H);
        glTextureSubImage2D(texture.id(), 0, 0, 0, W, H, GL_RGBA, GL_FLOAT, texels.data());
        return texture;
    };
    auto blurred = [&](float rightDepth) {
        GlTexture in = input(rightDepth);
        GlTexture out = createAoBufferTexture(W, H);
        ProgramCache programs;
        EXPECT_TRUE(bilateralBlur(programs, in, out, W, H, 4, 1.0f));
        std::vector<float> texels(static_cast<std::size_t>(W) * H * 4);
        glGetTextureImage(out.id(), 0, GL_RGBA, GL_FLOAT,
                          static_cast<GLsizei>(texels.size() * sizeof(float)), texels.data());
        return texels;
    };
    auto at = [&](const std::vector<float>& t, int x) { return t[(4 * W + x) * 4]; };

    const std::vector<float> edge = blurred(50.0f);  // 40 mm step, sigma 1 mm
    for (int x = 0; x < W; ++x) EXPECT_NEAR(at(edge, x), x < W / 2 ? 0.2f : 0.9f, 1e-4) << x;
    EXPECT_NEAR(edge[(4 * W + 12) * 4 + 1], 50.0f, 1e-4);  // depth passes through

    const std::vector<float> flat = blurred(10.0f);  // same surface: smoothed across
    EXPECT_GT(at(flat, W / 2 - 1), 0.3f);
    EXPECT_LT(at(flat, W / 2), 0.8f);
    EXPECT_LT(at(flat, W / 2 - 1), at(flat, W / 2));
}

TEST(VaoGLTest, PhantomMatchesGoldens) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(64)), "generic", "vao");
    EXPECT_EQ(checkGolden("phantom_vao", renderOk(scene)), "");
    scene.method = "vct";
    scene.parameters = {};
    EXPECT_EQ(checkGolden("phantom_vct", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
