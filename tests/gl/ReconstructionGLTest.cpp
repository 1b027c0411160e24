// The `reconstruction` parameter (shaders/common_bspline.glsl,
// docs/methods/baselines.md "Reconstruction"): wiring, and the invariant
// empty-space skipping relies on (a cubic B-spline sample reads voxels two
// beyond its brick, BrickGrid's apron).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

// The thick-axis variant is trilinear where no axis is thick (the phantom's
// voxels are cubes), while the full B-spline changes the image.
TEST(ReconstructionGLTest, ThickAxisVariantIsTrilinearOnIsotropicData) {
    for (const char* method : {"emission-absorption", "phong"}) {
        Scene scene = makeScene(phantom(), "generic", method);
        const Frame trilinear = renderOk(scene);
        setParameter(scene, "reconstruction=bspline-thick");
        EXPECT_EQ(compareFrames(trilinear, renderOk(scene), 0).maxAbs, 0) << method;
        setParameter(scene, "reconstruction=bspline");
        EXPECT_GT(compareFrames(trilinear, renderOk(scene), 0).maxAbs, 8) << method;
    }
}

// The methods that extend the ray cast (AO, obscurance, local histograms,
// their reference) take the option for the ray's own scalar lookup too:
// the same as trilinear on cubic voxels in its thick-axis form, different
// as a full B-spline.
TEST(ReconstructionGLTest, RayCastExtensionsTakeTheOption) {
    // 32^3: lhist's preprocessing and reference-bleed's rays are per voxel.
    static const auto small = std::make_shared<const Volume>(makeSheppLoganPhantom(32));
    for (const char* method : {"vao", "vct", "vom", "lhist", "reference-bleed"}) {
        Scene scene = makeScene(small, "generic", method);
        const Frame trilinear = renderOk(scene);
        setParameter(scene, "reconstruction=bspline-thick");
        EXPECT_EQ(compareFrames(trilinear, renderOk(scene), 0).maxAbs, 0) << method;
        setParameter(scene, "reconstruction=bspline");
        EXPECT_GT(compareFrames(trilinear, renderOk(scene), 0).maxAbs, 8) << method;
    }
}

// The cubic B-spline reproduces linear functions (its shifted weights sum
// to 1 and their first moment is the position), so on a ramp along x it
// equals the trilinear lookup away from the clamped faces. A fetch placed
// off by a fraction of a texel (the weights' ratio) shifts the ramp by
// several codes per column.
TEST(ReconstructionGLTest, BsplineReproducesALinearRamp) {
    const auto ramp = test::volumeFrom(
        glm::ivec3(32), [](int x, int, int) { return 8.0 * x; }, "ramp-x");
    auto tf = TransferFunction::fromPoints(
        {{0.0, {0.0f, 0.0f, 0.0f, 0.05f}}, {1.0, {1.0f, 1.0f, 1.0f, 0.05f}}});
    ASSERT_TRUE(tf);
    Scene scene = test::topDownScene(ramp, "emission-absorption", *tf, 32);
    const Frame trilinear = renderOk(scene);
    setParameter(scene, "reconstruction=bspline");
    const Frame bspline = renderOk(scene);
    ASSERT_EQ(trilinear.rgba.size(), bspline.rgba.size());
    int worst = 0;
    int columnsCompared = 0;
    for (int y = 2; y < 30; ++y)
        for (int x = 3; x < 29; ++x) {  // two voxels and a half away from the x faces
            const std::size_t i = (static_cast<std::size_t>(y) * 32 + x) * 4;
            worst = std::max(worst, std::abs(trilinear.rgba[i] - bspline.rgba[i]));
            ++columnsCompared;
        }
    EXPECT_GT(columnsCompared, 0);
    EXPECT_LE(worst, 1);
    // The ramp is there: the image rises across x.
    EXPECT_GT(trilinear.rgba[(16 * 32 + 28) * 4], trilinear.rgba[(16 * 32 + 3) * 4] + 20);
}

// One plane of voxels at z = 22 (brick 2 of 8 voxels); the camera looks
// down -z, so rays cross brick 3 first. A B-spline sample at z < 24.5 (texel
// units) in brick 3 still reads voxel 22, and the TF makes even that faint
// value visible (red), so a brick grid that saw only one voxel beyond each
// face (brick 3 empty) skipped it: the red layer went missing (maxAbs 94).
TEST(ReconstructionGLTest, SkippingKeepsTheBsplineImage) {
    const auto slab = test::volumeFrom(
        glm::ivec3(32), [](int, int, int z) { return z == 22 ? 255.0 : 0.0; }, "plane-z22");
    // Red only for f below 0.02 (what brick 3 sees of voxel 22: at most
    // 1/48), green from 0.03: a missing red layer shows over the green.
    // (Transparent up to f = 0.001: empty bricks must stay empty, the
    // occupancy test also reads the table entry above a brick's maximum.)
    auto tf = TransferFunction::fromPoints({{0.0, {1.0f, 0.0f, 0.0f, 0.0f}},
                                            {0.001, {1.0f, 0.0f, 0.0f, 0.0f}},
                                            {0.003, {1.0f, 0.0f, 0.0f, 0.6f}},
                                            {0.02, {1.0f, 0.0f, 0.0f, 0.6f}},
                                            {0.03, {0.0f, 1.0f, 0.0f, 1.0f}},
                                            {1.0, {0.0f, 1.0f, 0.0f, 1.0f}}});
    ASSERT_TRUE(tf);
    Scene scene = test::topDownScene(slab, "emission-absorption", *tf, 32);
    setParameter(scene, "reconstruction=bspline");
    const Frame skipping = renderOk(scene);
    scene.settings.emptySpaceSkipping = false;
    const Frame marching = renderOk(scene);
    EXPECT_LE(compareFrames(skipping, marching, 1).maxAbs, 1);
    EXPECT_GT(test::countForeground(marching), 900);
}

}  // namespace
}  // namespace obscura
