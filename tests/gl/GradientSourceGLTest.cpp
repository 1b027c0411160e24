// The lit ray casters' gradient, stored or on the fly (`gradients`,
// server/render/GradientSource.h; issue 17's compact structures): the two
// agree on 16- and 8-bit volumes for every method that shades with it, on
// the fly builds no gradient volume, and `auto` keeps the stored one only
// while it fits half the GPU budget.
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/GradientSource.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::sharedRenderer;
using test::statOf;

// The Shepp-Logan phantom as HU-like int16 (negative values, 8x the range).
std::shared_ptr<const Volume> phantom16() {
    static auto volume = std::make_shared<const Volume>(test::sheppLoganInt16(64));
    return volume;
}

std::shared_ptr<const Volume> phantom8() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

// Central differences a voxel apart commute with the trilinear (and the
// B-spline) reconstruction, so on the fly is the stored gradient exactly,
// up to rounding, where the stored one has 16 bits a component. For 8-bit
// data it has 8, and the stored shading is the one that is off.
struct Tolerance {
    double meanAbs;
    int maxAbs;
};
constexpr Tolerance WIDE{0.05, 2};    // measured 0.000 / 1
constexpr Tolerance NARROW{0.5, 12};  // measured 0.27 / 9

Frame renderWith(Scene scene, const char* gradients) {
    setParameter(scene, std::string("gradients=") + gradients);
    return renderOk(scene);
}

TEST(GradientSourceGLTest, OnTheFlyMatchesTheStoredGradientWithoutItsVolume) {
    for (const auto& [name, volume, reconstruction, tolerance] :
         {std::tuple{"int16", phantom16(), "trilinear", WIDE},
          std::tuple{"int16 bspline", phantom16(), "bspline", WIDE},
          std::tuple{"uint8", phantom8(), "trilinear", NARROW}}) {
        Scene scene = makeScene(volume, "generic", "phong", 96);
        setParameter(scene, std::string("reconstruction=") + reconstruction);
        const Frame stored = renderWith(scene, "stored");
        const Frame onTheFly = renderWith(scene, "on-the-fly");
        ASSERT_GT(countForeground(stored), 1000) << name;
        EXPECT_EQ(statOf(stored, "gradientOnTheFly"), 0.0) << name;
        EXPECT_EQ(statOf(onTheFly, "gradientOnTheFly"), 1.0) << name;
        const auto d = compareFrames(onTheFly, stored, 8);
        EXPECT_LE(d.meanAbs, tolerance.meanAbs) << name;
        EXPECT_LE(d.maxAbs, tolerance.maxAbs) << name;
        // Its structures are the stored frame's less the whole gradient volume.
        EXPECT_LE(onTheFly.structureBytes + gradientVolumeBytes(*volume), stored.structureBytes)
            << name;
    }
}

TEST(GradientSourceGLTest, AutoKeepsTheStoredGradientOnlyWithinHalfTheBudget) {
    const Scene scene = makeScene(phantom16(), "generic", "phong", 64);
    StructureCache& cache = sharedRenderer().cache();
    const Frame roomy = renderOk(scene);
    EXPECT_EQ(statOf(roomy, "gradientOnTheFly"), 0.0);
    const std::size_t budget = cache.budgetBytes();
    // 64^3 x 8 B = 2 MiB of gradient, over half of 2.5 MiB; with the
    // scalar's 0.5 MiB the stored one would not fit at all.
    constexpr std::size_t TIGHT = 5u << 19;
    cache.setBudgetBytes(TIGHT);
    const Frame tight = renderOk(scene);
    const auto resident = cache.stats().residentBytes;
    cache.setBudgetBytes(budget);
    EXPECT_EQ(statOf(tight, "gradientOnTheFly"), 1.0);
    EXPECT_LE(tight.structureBytes, TIGHT);
    EXPECT_LE(resident, TIGHT);
    EXPECT_LE(compareFrames(tight, roomy, 8).maxAbs, WIDE.maxAbs);
}

// Every method that shades with the gradient reads it through
// volume_gradient.glsl: each one's image on the fly is its stored image.
TEST(GradientSourceGLTest, EveryLitMethodShadesWithTheGradientOnTheFly) {
    for (const char* method : {"phong", "lightvol", "dsat3d", "vom", "vao", "vct", "lhist"}) {
        Scene scene = makeScene(phantom16(), "generic", method, 64);
        const std::string name(method);
        if (name == "dsat3d" || name == "vom" || name == "vao" || name == "vct")
            setParameter(scene, "lighting=phong");
        const Frame stored = renderWith(scene, "stored");
        const Frame onTheFly = renderWith(scene, "on-the-fly");
        ASSERT_GT(countForeground(stored), 500) << name;
        EXPECT_EQ(statOf(onTheFly, "gradientOnTheFly"), 1.0) << name;
        const auto d = compareFrames(onTheFly, stored, 8);
        EXPECT_LE(d.meanAbs, WIDE.meanAbs) << name;
        EXPECT_LE(d.maxAbs, WIDE.maxAbs) << name;
    }
}

}  // namespace
}  // namespace obscura
