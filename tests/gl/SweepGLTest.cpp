// Frames of dos and mdos drawn as ranges of their sweep (Scene::sweep,
// RenderMethod::supportsSweeps; docs/server.md "Many users on one render
// thread"): occlusion crosses every row, so a long frame is cut into ranges
// of its slices instead of bands. The ranges put together are the whole
// frame's pixels exactly, also when other sessions' frames (on the method's
// shared buffers) and their own sweeps are drawn in between: the method
// keeps each requester's targets.
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using test::makeScene;
using test::renderOk;
using test::sharedRenderer;

constexpr std::uint64_t HEAVY = 41;  // the requester drawn in ranges
constexpr std::uint64_t OTHER = 42;  // another session

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

struct SweepCase {
    const char* method;
    const char* passes;  // 1: straight into the frame; 2: through the pass accumulation
};

class SweepGLTest : public ::testing::TestWithParam<SweepCase> {
  protected:
    Scene scene() const {
        Scene s = makeScene(phantom(), "generic", GetParam().method, 64);
        s.viewport = {72, 61};
        test::setParameter(s, GetParam().passes);
        s.light.type = LightType::Directional;  // mdos: a tilted kernel
        s.light.direction = glm::normalize(glm::vec3(-0.5f, -0.3f, -1.0f));
        return s;
    }
    // Another session's view at the same viewport: the same shared buffers.
    Scene otherView() const {
        Scene s = scene();
        s.camera = Camera::orbit(120.0f, -40.0f, 2.0f, s.boundingRadius());
        return s;
    }
};

int sweepStepsOf(const Frame& frame) {
    const auto it = frame.stats.find("sweepSteps");
    return it == frame.stats.end() ? 0 : static_cast<int>(it->second);
}

// The heavy scene drawn as ranges of its sweep, each slice in `bands` bands
// of rows, of uneven lengths; between them another session's whole frame,
// and its own sweep begun and left half done. Returns the last range's frame.
Frame drawInRanges(Scene heavy, int bands, Scene other) {
    heavy.sweep = {0, 1, bands};
    auto probe = sharedRenderer().render(heavy, HEAVY);
    EXPECT_TRUE(probe) << probe.message();
    if (!probe) return {};
    const int steps = sweepStepsOf(*probe);
    EXPECT_GT(steps, 40 * bands) << "sweepSteps " << steps;
    EXPECT_GE(probe->stats.at("sweepKeptBytes"), 72.0 * 61.0 * 36.0);
    const std::vector<int> counts = {steps / 3, 7, 1, steps};
    int first = 1;
    for (std::size_t i = 0; i < counts.size(); ++i) {
        renderOk(other);
        if (i == 1) {
            other.sweep = {0, 5, 1};
            auto begun = sharedRenderer().render(other, OTHER);
            EXPECT_TRUE(begun) << begun.message();
            if (begun) {
                EXPECT_EQ(begun->height, 0);
            }
            other.sweep = {};
        }
        heavy.sweep = {first, counts[i], bands};
        auto range = sharedRenderer().render(heavy, HEAVY);
        EXPECT_TRUE(range) << range.message();
        if (!range) return {};
        first = std::min(steps, first + counts[i]);
        EXPECT_EQ(range->stats.at("sweepDone"), first);
        if (first == steps) {
            sharedRenderer().forget(OTHER);
            return std::move(*range);
        }
        EXPECT_EQ(range->height, 0) << "a range with steps left reads nothing back";
        EXPECT_TRUE(range->rgba.empty());
    }
    return {};
}

TEST_P(SweepGLTest, RangesPutTogetherAreTheWholeFrame) {
    const Frame whole = renderOk(scene());
    ASSERT_EQ(whole.height, 61);
    EXPECT_GT(test::countForeground(whole), 200);
    // Whole slices, and slices in 3 bands of rows (20, 20, 21).
    for (int bands : {1, 3}) {
        const Frame last = drawInRanges(scene(), bands, otherView());
        ASSERT_EQ(last.height, 61) << bands << " bands";
        ASSERT_EQ(last.rgba.size(), whole.rgba.size());
        EXPECT_EQ(std::memcmp(last.rgba.data(), whole.rgba.data(), whole.rgba.size()), 0)
            << GetParam().method << ", " << bands
            << " bands: the ranges differ from the whole frame";
    }
}

TEST_P(SweepGLTest, ARangeGoesOnOnlyFromTheKeptSweep) {
    Scene heavy = scene();
    heavy.sweep = {0, 10};
    ASSERT_TRUE(sharedRenderer().render(heavy, HEAVY));
    // Not where the kept sweep stands: refused, not drawn on foreign targets.
    heavy.sweep = {12, 10};
    EXPECT_FALSE(sharedRenderer().render(heavy, HEAVY));
    // Another requester has no sweep to go on from.
    heavy.sweep = {10, 10};
    EXPECT_FALSE(sharedRenderer().render(heavy, OTHER));
    // Forgotten (the frame dropped, the session gone): its targets are freed.
    sharedRenderer().forget(HEAVY);
    EXPECT_FALSE(sharedRenderer().render(heavy, HEAVY));
    // A finished sweep keeps nothing either.
    heavy.sweep = {0, 1 << 20};
    auto done = sharedRenderer().render(heavy, HEAVY);
    ASSERT_TRUE(done) << done.message();
    EXPECT_EQ(done->height, 61);
    heavy.sweep = {1, 10};
    EXPECT_FALSE(sharedRenderer().render(heavy, HEAVY));
    // Bands: 1 .. the viewport's rows.
    for (int bands : {0, 62}) {
        heavy.sweep = {0, 10, bands};
        EXPECT_FALSE(sharedRenderer().render(heavy, HEAVY)) << bands;
    }
}

std::string sweepCaseName(const ::testing::TestParamInfo<SweepCase>& test) {
    return std::string(test.param.method) + "_" + (test.param.passes[7] == '1' ? "1" : "2") +
           "pass";
}

INSTANTIATE_TEST_SUITE_P(Methods, SweepGLTest,
                         ::testing::Values(SweepCase{"dos", "passes=1"},
                                           SweepCase{"mdos", "passes=2"},
                                           SweepCase{"mdos", "passes=1"}),
                         sweepCaseName);

TEST(SweepGLTest, MethodsWithoutSweepsRefuseARange) {
    Scene scene = makeScene(phantom(), "generic", "phong", 32);
    scene.sweep = {0, 4};
    auto frame = sharedRenderer().render(scene, HEAVY);
    ASSERT_FALSE(frame);
    EXPECT_NE(frame.message().find("sweep"), std::string::npos) << frame.message();
}

}  // namespace
}  // namespace obscura
