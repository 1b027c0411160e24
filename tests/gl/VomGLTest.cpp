// vom (diaz2010 section 4, docs/methods/vom.md): halos outside an object
// that decay with distance, vicinity darkening of a wall behind a floater
// (and none far from it), structure selection, and a golden image.
#include <cmath>
#include <functional>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::sharedRenderer;
using test::volumeFrom;

TransferFunction opaqueAboveHalf() {
    return *TransferFunction::fromPoints({{0.0, glm::vec4(0.8f, 0.8f, 0.8f, 0.0f)},
                                          {0.2999, glm::vec4(0.8f, 0.8f, 0.8f, 0.0f)},
                                          {0.3001, glm::vec4(0.8f, 0.8f, 0.8f, 1.0f)},
                                          {1.0, glm::vec4(0.8f, 0.8f, 0.8f, 1.0f)}});
}

// Orthographic, from +z, 1 px per mm over a 64^3 box.
Scene topScene(std::shared_ptr<const Volume> volume, const std::string& method) {
    Scene scene = makeScene(std::move(volume), "generic", method, 64);
    scene.transferFunction = opaqueAboveHalf();
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 64.0f;
    scene.settings.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return scene;
}

int channel(const Frame& f, int x, int y, int c) {
    return f.rgba[(static_cast<std::size_t>(y) * f.width + x) * 4 + c];
}

// Chebyshev distance in pixels from (x, y) to the nearest pixel of `mask`
// (the halo region is a square).
double distanceTo(const std::vector<bool>& mask, int w, int h, int x, int y) {
    double best = 1e9;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            if (mask[static_cast<std::size_t>(j) * w + i])
                best = std::min(best, double(std::max(std::abs(i - x), std::abs(j - y))));
    return best;
}

std::shared_ptr<const Volume> ball() {
    static auto volume = volumeFrom({64, 64, 64}, [](int x, int y, int z) {
        return std::hypot(x - 31.5, y - 31.5, z - 31.5) < 14.0 ? 255.0 : 0.0;
    });
    return volume;
}

TEST(VomGLTest, HaloAppearsOutsideTheObjectAndDecays) {
    Scene plain = topScene(ball(), "emission-absorption");
    const Frame reference = renderOk(plain);
    Scene scene = topScene(ball(), "vom");
    setParameter(scene, "vicinityFactor=0");
    setParameter(scene, "haloWeight=6");
    setParameter(scene, "haloSize=6");
    setParameter(scene, "haloColor=1,0,0");
    const Frame halo = renderOk(scene);

    const int w = reference.width;
    std::vector<bool> object(static_cast<std::size_t>(w) * w);
    for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x)
            object[static_cast<std::size_t>(y) * w + x] = channel(reference, x, y, 1) > 0;
    double nearSum = 0.0, farSum = 0.0;
    int nearCount = 0, farCount = 0;
    for (int y = 0; y < w; ++y)
        for (int x = 0; x < w; ++x) {
            if (object[static_cast<std::size_t>(y) * w + x]) {
                // Inside: the ray-cast colour, untouched.
                for (int c = 0; c < 3; ++c)
                    ASSERT_EQ(channel(halo, x, y, c), channel(reference, x, y, c));
                continue;
            }
            EXPECT_EQ(channel(halo, x, y, 1), 0);  // the halo is red
            const double d = distanceTo(object, w, w, x, y);
            if (d > 6.5) {
                EXPECT_EQ(channel(halo, x, y, 0), 0) << x << "," << y;  // beyond the halo size
            } else if (d <= 2.0) {
                nearSum += channel(halo, x, y, 0);
                ++nearCount;
            } else if (d > 4.0) {
                farSum += channel(halo, x, y, 0);
                ++farCount;
            }
        }
    ASSERT_GT(nearCount, 0);
    ASSERT_GT(farCount, 0);
    EXPECT_GT(nearSum / nearCount, 60.0);                       // visible next to the object
    EXPECT_GT(nearSum / nearCount, 2.0 * (farSum / farCount));  // and decaying outwards
}

TEST(VomGLTest, WallDarkensAroundAFloaterOnly) {
    // A wall 8..15 mm high with a ball floating above it, seen from above.
    auto volume = volumeFrom({64, 64, 64}, [](int x, int y, int z) {
        const bool wall = z >= 8 && z < 16;
        const bool floater = std::hypot(x - 31.5, y - 31.5, z - 44.5) < 6.0;
        return wall || floater ? 255.0 : 0.0;
    });
    const Frame plain = renderOk(topScene(volume, "emission-absorption"));
    Scene scene = topScene(volume, "vom");
    const Frame vom = renderOk(scene);
    // Wall far from the floater: its whole region is at one depth, no change.
    EXPECT_NEAR(channel(vom, 5, 5, 0), channel(plain, 5, 5, 0), 1);
    EXPECT_NEAR(channel(vom, 58, 32, 0), channel(plain, 58, 32, 0), 1);
    // Wall just outside the floater's silhouette (radius 6 px): darkened.
    EXPECT_LT(channel(vom, 31, 40, 0), 0.8 * channel(plain, 31, 40, 0));
    // Top of the floater: in front of its neighbourhood, not darkened.
    EXPECT_NEAR(channel(vom, 31, 31, 0), channel(plain, 31, 31, 0), 1);
}

TEST(VomGLTest, SelectionOutsideTheObjectsRangeRemovesItsHalo) {
    Scene scene = topScene(ball(), "vom");
    setParameter(scene, "haloWeight=6");
    setParameter(scene, "haloColor=1,0,0");
    setParameter(scene, "selectMin=0");
    setParameter(scene, "selectMax=0.2");  // the ball is f = 1: not selected
    const Frame frame = renderOk(scene);
    int red = 0;
    for (std::size_t i = 0; i < frame.rgba.size(); i += 4)
        if (frame.rgba[i] > 0 && frame.rgba[i + 1] == 0) ++red;
    EXPECT_EQ(red, 0);
}

TEST(VomGLTest, PhantomHaloMatchesGolden) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(64)), "generic", "vom");
    scene.settings.background = glm::vec4(1.0f, 1.0f, 1.0f, 1.0f);
    setParameter(scene, "haloWeight=4");
    setParameter(scene, "halo3d=true");
    EXPECT_EQ(checkGolden("phantom_vom_halo", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
