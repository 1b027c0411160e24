// lightvol's build in steps (docs/methods/lightvol.md, "Builds in steps"):
// under a structure budget a fine light volume is built over several
// frames, which shade with a coarse preview meanwhile; the volume it ends
// with is the one built whole, the bands of a frame shade alike, and the
// passes that would repeat the preview only advance the build.
#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "render/lighting/IlluminationVolume.h"
#include "render/methods/LightVolumeMethod.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::shapeVolume;
using test::sharedRenderer;
using test::statOf;
using test::stepTf;

// Enough that even one slice passes it: every call advances one slice.
constexpr float TINY_BUDGET_MS = 0.001f;

std::shared_ptr<const Volume> blocksVolume() {
    // 48^3 at resolution 1: two faces of 48^3 RGBA16F cells are 3.5 MiB of
    // temporaries, past what is built whole under a budget.
    return shapeVolume(glm::ivec3(48), [](int x, int, int z) {
        return (z >= 3 && z <= 8) || (x >= 12 && x <= 24 && z >= 16 && z <= 26);
    });
}

bool currentVolumeCached(const Scene& scene) {
    return sharedRenderer().cache().lookup(LightVolumeMethod::illuminationKey(
               scene, sharedRenderer().cache().budgetBytes())) != nullptr;
}

// The blocks under a directional light, on a fixed grid, with no volume
// of theirs in the shared cache yet (the tests share the volume).
Scene stepsScene(int size) {
    Scene scene = makeScene(blocksVolume(), "generic", "lightvol", size);
    setParameter(scene, "levelFromImage=off");
    setParameter(scene, "resolution=1");
    scene.transferFunction = stepTf(0.9f);
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 52.0f;
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::vec3(0.6f, 0.0f, -0.8f);  // two faces propagated
    sharedRenderer().cache().erase(
        LightVolumeMethod::illuminationKey(scene, sharedRenderer().cache().budgetBytes()));
    return scene;
}

// Frames under the budget shade with the preview, marked as refining
// (samples 1, converged 0) with their build's progress, until the build is
// done; that frame equals the frame of the volume built whole, to the bit.
TEST(LightVolumeSteps, TheBuildEndsWithTheVolumeBuiltWhole) {
    Scene scene = stepsScene(48);
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    int previews = 0;
    double lastProgress = -1.0;
    Frame frame;
    for (int i = 0; i < 400; ++i) {
        frame = renderOk(scene);
        if (statOf(frame, "lightvolPreview") == 0.0) break;
        ++previews;
        EXPECT_EQ(statOf(frame, "samples"), 1.0);
        EXPECT_EQ(statOf(frame, "converged"), 0.0);
        const double progress = statOf(frame, "lightvolBuildProgress");
        EXPECT_GE(progress, lastProgress);
        EXPECT_LT(progress, 1.0);
        lastProgress = progress;
        EXPECT_FALSE(currentVolumeCached(scene));
    }
    // 2 x 48 slices, one per frame after the first.
    EXPECT_GE(previews, 90);
    ASSERT_EQ(statOf(frame, "lightvolPreview"), 0.0) << "not done after 400 frames";
    EXPECT_EQ(statOf(frame, "samples"), -1.0);  // an ordinary frame again
    EXPECT_TRUE(currentVolumeCached(scene));
    // And later frames use it without a build.
    EXPECT_EQ(statOf(renderOk(scene), "lightvolRebuilt"), 0.0);

    Scene whole = stepsScene(48);  // erases the volume: built whole now
    const Frame expected = renderOk(whole);
    EXPECT_EQ(statOf(expected, "lightvolPreview"), 0.0);
    EXPECT_EQ(statOf(expected, "lightvolRebuilt"), 1.0);
    const auto diff = compareFrames(frame, expected);
    EXPECT_EQ(diff.maxAbs, 0) << diff.meanAbs;
}

// A pass drawn without its image (imageOnBatchEnd: a final frame's later
// passes) only advances the build while the preview would be drawn again.
TEST(LightVolumeSteps, PassesThatWouldRepeatThePreviewOnlyBuild) {
    Scene scene = stepsScene(48);
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    scene.imageOnBatchEnd = true;
    Frame frame;
    int skipped = 0;
    for (int i = 0; i < 400; ++i) {
        frame = renderOk(scene);
        if (statOf(frame, "lightvolPreview") == 0.0) break;
        EXPECT_TRUE(frame.rgba.empty());
        EXPECT_EQ(statOf(frame, "batchComplete"), 0.0);
        ++skipped;
    }
    EXPECT_GE(skipped, 90);
    EXPECT_FALSE(frame.rgba.empty());  // the level's volume drawn
}

// Drawn in bands of one row (as the render service draws long frames), a
// frame keeps the volume its first band chose: the build that ends midway
// through a frame shows from the next frame on, never as a seam.
TEST(LightVolumeSteps, TheBandsOfAFrameShadeAlike) {
    Scene scene = stepsScene(64);
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    bool endedMidFrame = false;
    bool finished = false;
    for (int f = 0; f < 10 && !finished; ++f) {
        double first = -1.0;
        for (int row = 0; row < scene.viewport.y; ++row) {
            scene.rows = {row, row + 1};
            const Frame band = renderOk(scene);
            const double preview = statOf(band, "lightvolPreview");
            if (row == 0) first = preview;
            ASSERT_EQ(preview, first) << "frame " << f << " row " << row;
        }
        finished = first == 0.0;
        if (!finished && currentVolumeCached(scene)) endedMidFrame = true;
    }
    EXPECT_TRUE(finished);
    EXPECT_TRUE(endedMidFrame);
}

// A light that moves every frame gets a new preview each frame, and no
// fine build is begun (its temporaries allocated) for inputs seen once.
TEST(LightVolumeSteps, AMovingLightGetsPreviewsWithoutBuilding) {
    Scene scene = stepsScene(48);
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    for (int i = 0; i < 6; ++i) {
        scene.light.direction = glm::normalize(glm::vec3(0.6f, 0.1f * i, -0.8f));
        const Frame frame = renderOk(scene);
        EXPECT_EQ(statOf(frame, "lightvolPreview"), 1.0);
        EXPECT_EQ(statOf(frame, "lightvolBuildProgress"), 0.0);
    }
}

// A frame the service drops (new input during a frame in bands) forgets
// only that frame: the build goes on where it was. A session that leaves
// loses its builds.
TEST(LightVolumeSteps, ADroppedFrameKeepsTheBuildADepartedSessionDoesNot) {
    Scene scene = stepsScene(48);
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    constexpr std::uint64_t SESSION = 77;
    auto progressOf = [&] {
        auto frame = sharedRenderer().render(scene, SESSION);
        EXPECT_TRUE(frame) << frame.message();
        return frame ? statOf(*frame, "lightvolBuildProgress") : -1.0;
    };
    for (int i = 0; i < 10; ++i) progressOf();
    const double before = progressOf();
    EXPECT_GT(before, 0.05);
    sharedRenderer().forget(SESSION);
    EXPECT_GT(progressOf(), before);
    sharedRenderer().depart(SESSION);
    EXPECT_EQ(progressOf(), 0.0);  // planned afresh, not begun
}

}  // namespace
}  // namespace obscura
