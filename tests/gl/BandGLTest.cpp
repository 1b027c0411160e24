// Frames drawn as bands of rows (Scene::rows, RenderMethod::supportsTiles):
// the bands put together are the whole frame's pixels exactly, for every
// method that says it can draw them, so the server may slice a long frame
// without changing a pixel; the others refuse a band.
#include <cstring>
#include <string>
#include <string_view>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using test::makeScene;
using test::renderOk;
using test::sharedRenderer;

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

// The frame drawn in bands of the given heights (top first), put together;
// its stat rayIterations is the sum of the bands'.
Frame renderInBands(Scene scene, const std::vector<int>& heights) {
    Frame whole;
    whole.width = scene.viewport.x;
    whole.height = scene.viewport.y;
    whole.rgba.assign(static_cast<std::size_t>(whole.width) * whole.height * 4, 0);
    int row = 0;
    double iterations = 0.0;
    for (int h : heights) {
        scene.rows = {row, row + h};
        auto band = sharedRenderer().render(scene);
        EXPECT_TRUE(band) << band.message();
        if (!band) return {};
        EXPECT_EQ(band->width, whole.width);
        EXPECT_EQ(band->height, h);
        EXPECT_EQ(band->rowBegin, row);
        std::memcpy(whole.rgba.data() + static_cast<std::size_t>(row) * whole.width * 4,
                    band->rgba.data(), band->rgba.size());
        iterations += band->stats["rayIterations"];
        row += h;
    }
    EXPECT_EQ(row, whole.height);
    whole.stats["rayIterations"] = iterations;
    return whole;
}

class BandGLTest : public ::testing::TestWithParam<const char*> {};

TEST_P(BandGLTest, BandsPutTogetherAreTheWholeFrame) {
    Scene scene = makeScene(phantom(), "generic", GetParam(), 64);
    scene.viewport = {72, 61};  // odd sizes: bands of uneven heights
    scene.settings.countRaySamples = true;
    const Frame whole = renderOk(scene);
    ASSERT_EQ(whole.height, 61);
    // Draw other bands in between, as the server does for other sessions.
    const Frame banded = renderInBands(scene, {1, 20, 17, 23});
    ASSERT_EQ(banded.rgba.size(), whole.rgba.size());
    EXPECT_EQ(std::memcmp(banded.rgba.data(), whole.rgba.data(), whole.rgba.size()), 0)
        << GetParam() << ": the bands differ from the whole frame";
    EXPECT_GT(test::countForeground(whole), 200);  // not an empty picture
    // Each band marched only its own rows' rays: together, the frame's
    // (`slices` casts no rays: it composites view-aligned slices).
    if (std::string_view(GetParam()) == "slices") return;
    EXPECT_GT(whole.stats.at("rayIterations"), 0.0);
    EXPECT_EQ(banded.stats.at("rayIterations"), whole.stats.at("rayIterations"));
}

INSTANTIATE_TEST_SUITE_P(Methods, BandGLTest,
                         ::testing::Values("emission-absorption", "phong", "lightvol", "dsat3d",
                                           "lhist", "slices"));

// vao and vct blur their AO buffer across rows, vom sums regions of the
// depth map around each pixel: a band also casts the rays of that apron
// (more ray iterations than the whole frame), and its pixels are still
// exactly the whole frame's.
struct ApronCase {
    const char* method;
    const char* parameter;  // one that reaches across rows
};

class ApronBandGLTest : public ::testing::TestWithParam<ApronCase> {};

TEST_P(ApronBandGLTest, BandsWithTheirApronAreTheWholeFrame) {
    Scene scene = makeScene(phantom(), "generic", GetParam().method, 64);
    scene.viewport = {72, 61};
    scene.settings.countRaySamples = true;
    test::setParameter(scene, GetParam().parameter);
    // The screen buffers hold another view first (as after another session's
    // frame): a band whose blur read rows it did not cast would show it.
    Scene other = scene;
    other.camera = Camera::orbit(120.0f, -40.0f, 2.0f, scene.boundingRadius());
    renderOk(other);
    const Frame banded = renderInBands(scene, {1, 20, 17, 23});
    const Frame whole = renderOk(scene);
    ASSERT_EQ(banded.rgba.size(), whole.rgba.size());
    EXPECT_EQ(std::memcmp(banded.rgba.data(), whole.rgba.data(), whole.rgba.size()), 0)
        << GetParam().method << ": the bands differ from the whole frame";
    EXPECT_GT(test::countForeground(whole), 200);
    EXPECT_GT(banded.stats.at("rayIterations"), whole.stats.at("rayIterations"));
}

std::string apronCaseName(const ::testing::TestParamInfo<ApronCase>& test) {
    return test.param.method;
}

INSTANTIATE_TEST_SUITE_P(Methods, ApronBandGLTest,
                         ::testing::Values(ApronCase{"vao", "blurRadius=3"},
                                           ApronCase{"vct", "blurRadius=3"},
                                           ApronCase{"vom", "haloSize=9"}),
                         apronCaseName);

TEST(BandGLTest, MethodsWithScreenSpacePassesRefuseABand) {
    for (const char* method : {"dos", "mdos", "reference-ao"}) {
        Scene scene = makeScene(phantom(), "generic", method, 32);
        scene.rows = {0, 8};
        auto band = sharedRenderer().render(scene);
        ASSERT_FALSE(band) << method;
        EXPECT_NE(band.message().find("band"), std::string::npos) << band.message();
    }
}

TEST(BandGLTest, BandOutsideTheViewportIsRefused) {
    Scene scene = makeScene(phantom(), "generic", "phong", 32);
    scene.rows = {16, 40};
    EXPECT_FALSE(sharedRenderer().render(scene));
    scene.rows = {-1, 8};
    EXPECT_FALSE(sharedRenderer().render(scene));
}

}  // namespace
}  // namespace obscura
