// dsat3d (diaz2010 section 5, docs/methods/dsat3d.md): Eq. 12-14 on an
// analytic half-space, no table rebuild on TF changes, memory reported,
// and a golden image.
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/methods/Dsat3dMethod.h"
#include "render/sat/DensitySat.h"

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

Scene topScene(std::shared_ptr<const Volume> volume, const std::string& method, float height) {
    Scene scene = makeScene(std::move(volume), "generic", method, 32);
    scene.transferFunction = stepTf(1.0f);
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = height;
    scene.settings.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return scene;
}

double meanRed(const Frame& frame) {
    double sum = 0.0;
    for (std::size_t i = 0; i < frame.rgba.size(); i += 4) sum += frame.rgba[i];
    return sum / static_cast<double>(frame.rgba.size() / 4);
}

double smoothstep(double e0, double e1, double x) {
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

// Opaque half-space z < 32 seen from +z: at the first hit the 4 lower
// octants average f = 1 (Opacity 1), the 4 upper ones f = 0, so Eq. 12
// gives sqrt(4/8) everywhere and the pixel is 255 (1 - smoothstep(0, 0.99,
// 0.7071)) = 50.6; weighting octants by the outward normal leaves only the
// empty upper ones: no occlusion, as the reference's hemisphere (V = 1).
TEST(Dsat3dGLTest, HalfSpaceOcclusionMatchesEq12ClosedForm) {
    auto volume = shapeVolume({64, 64, 64}, [](int, int, int z) { return z < 32; });
    Scene scene = topScene(volume, "dsat3d", 16.0f);
    setParameter(scene, "octants=all");
    const double expected = 255.0 * (1.0 - smoothstep(0.0, 0.99, std::sqrt(0.5)));
    const Frame all = renderOk(scene);
    for (std::size_t i = 0; i < all.rgba.size(); i += 4)
        ASSERT_NEAR(all.rgba[i], expected, 1.0) << "pixel " << i / 4;

    // Eq. 14's subtraction equals the product for a white surface and colour.
    setParameter(scene, "combine=subtract");
    EXPECT_NEAR(meanRed(renderOk(scene)), expected, 1.0);
    setParameter(scene, "combine=multiply");

    setParameter(scene, "octants=normal-facing");
    const Frame facing = renderOk(scene);
    EXPECT_NEAR(meanRed(facing), 255.0, 0.5);

    // minDark above the occlusion (Eq. 13) removes the darkening.
    setParameter(scene, "octants=all");
    setParameter(scene, "minDark=0.75");
    EXPECT_NEAR(meanRed(renderOk(scene)), 255.0, 0.5);
    // strength scales it.
    setParameter(scene, "minDark=0");
    setParameter(scene, "strength=0.5");
    EXPECT_NEAR(meanRed(renderOk(scene)), 255.0 - 0.5 * (255.0 - expected), 1.0);
}

// A floor with a wall standing on it: the floor darkens towards the wall
// (an occluder in its open hemisphere), and far from it stays unoccluded.
TEST(Dsat3dGLTest, FloorDarkensTowardsAWall) {
    auto volume = shapeVolume({64, 64, 64}, [](int x, int, int z) { return z < 24 || x >= 40; });
    Scene scene = topScene(volume, "dsat3d", 64.0f);
    scene.viewport = {64, 64};
    setParameter(scene, "octants=normal-facing");
    const Frame frame = renderOk(scene);
    // Columns: image x grows with world x; the wall face is at x = 40 mm (px 40).
    auto at = [&](int x, int y) { return frame.rgba[(static_cast<std::size_t>(y) * 64 + x) * 4]; };
    EXPECT_GT(at(20, 32), 250);         // floor 20 voxels from the wall: open
    EXPECT_LT(at(38, 32), at(30, 32));  // darker closer to the wall
    EXPECT_LT(at(38, 32), 200);
}

// The paper's table (table=density) sums the scalar: TF changes reuse it.
TEST(Dsat3dGLTest, TransferFunctionChangeDoesNotRebuildTheDensityTable) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(48)), "generic", "dsat3d");
    setParameter(scene, "table=density");
    const Frame first = renderOk(scene);
    const std::string key = Dsat3dMethod::densitySatKey(scene);
    const auto table = sharedRenderer().cache().lookup(key);
    ASSERT_NE(table, nullptr);
    EXPECT_NE(first.stats.find("satBuildMs"), first.stats.end());

    scene.transferFunction = stepTf(0.6f);
    const Frame second = renderOk(scene);
    EXPECT_EQ(sharedRenderer().cache().lookup(key), table);  // same object: not rebuilt
    EXPECT_GT(compareFrames(first, second).meanAbs, 1.0);    // but the image follows the TF

    // The table is reported with the frame's structures: 4 B/voxel.
    bool reported = false;
    for (const StructureUse& use : second.structures)
        if (use.key == key) {
            reported = true;
            EXPECT_EQ(use.bytes, std::size_t{48} * 48 * 48 * 4);
        }
    EXPECT_TRUE(reported);
}

// table=opacity (the default) sums the TF's opacity per voxel: a TF change
// rewrites its one entry (a new table under the same key, the old one gone,
// not a second entry per TF), a camera move keeps it, and the density table
// is never built.
TEST(Dsat3dGLTest, TransferFunctionChangeRewritesTheOpacityTable) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(44)), "generic", "dsat3d");
    const Frame first = renderOk(scene);
    std::string key;
    for (const StructureUse& use : first.structures)
        if (use.key.find("dsat3d-opacity-sat") != std::string::npos) key = use.key;
    ASSERT_FALSE(key.empty());
    EXPECT_EQ(key.find("/tf/"), std::string::npos);  // one entry whatever the TF
    const auto table = sharedRenderer().cache().lookup(key);
    ASSERT_NE(table, nullptr);
    EXPECT_EQ(sharedRenderer().cache().lookup(Dsat3dMethod::densitySatKey(scene)), nullptr);

    scene.camera = Camera::orbit(50.0f, 10.0f, 2.0f, scene.boundingRadius());
    renderOk(scene);
    EXPECT_EQ(sharedRenderer().cache().lookup(key), table);

    scene.transferFunction = stepTf(0.6f);
    const Frame relit = renderOk(scene);
    const auto rebuilt = sharedRenderer().cache().lookup(key);
    ASSERT_NE(rebuilt, nullptr);
    EXPECT_NE(rebuilt, table);
    int opacityTables = 0;
    for (const StructureUse& use : relit.structures)
        opacityTables += use.key.find("dsat3d-opacity-sat") != std::string::npos ? 1 : 0;
    EXPECT_EQ(opacityTables, 1);
}

TEST(Dsat3dGLTest, RadiusBeyondTheExactLimitIsRejected) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(32)), "generic", "dsat3d");
    const RenderMethod* method = sharedRenderer().findMethod("dsat3d");
    ASSERT_NE(method, nullptr);
    EXPECT_FALSE(scene.parameters.setFromString(
        method->parameters(), "radius=" + std::to_string(DensitySat::MAX_EXACT_EDGE + 1)));
}

TEST(Dsat3dGLTest, PhantomMatchesGolden) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(64)), "generic", "dsat3d");
    EXPECT_EQ(checkGolden("phantom_dsat3d", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
