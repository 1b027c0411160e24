// The stored gradient built in steps (docs/methods/baselines.md, "Gradients
// built in steps"): boxes dispatched one call at a time fill the texture the
// one-call build fills, to the bit; under a structure budget a large
// volume's lit frames take the gradient on the fly, refining, until the
// build is in, and the passes that would repeat such a frame only build.
#include <vector>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/render/RenderContext.h"
#include "obscura/render/StructureKey.h"
#include "render/GradientBuild.h"
#include "render/VolumeTexture.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::renderOk;
using test::sharedRenderer;
using test::statOf;

// Enough that even one box passes it: every call advances one box.
constexpr float TINY_BUDGET_MS = 0.001f;

std::vector<std::uint16_t> readRgba16(const GlTexture& texture, glm::ivec3 d) {
    std::vector<std::uint16_t> texels(static_cast<std::size_t>(d.x) * d.y * d.z * 4);
    glGetTextureImage(texture.id(), 0, GL_RGBA, GL_UNSIGNED_SHORT,
                      static_cast<GLsizei>(texels.size() * sizeof(std::uint16_t)), texels.data());
    return texels;
}

TEST(GradientSteps, BoxesFillTheTextureOfTheWholeBuild) {
    // 400 x 360 x 6: two boxes of rows per slab (320 and 40 rows), a slab of
    // 4 slices and one of 2, so every edge of a box is crossed.
    Volume volume(glm::ivec3(400, 360, 6), ScalarType::Int16);
    for (int z = 0; z < 6; ++z)
        for (int y = 0; y < 360; ++y)
            for (int x = 0; x < 400; ++x)
                volume.setValue(x, y, z, ((x * 37 + y * y * 11 + z * 1013) % 4000) - 1000);
    sharedRenderer();  // the GL context
    auto scalar = VolumeTexture::create(volume);
    ASSERT_TRUE(scalar) << scalar.message();
    ProgramCache programs;
    auto whole = GradientVolume::build(programs, **scalar);
    ASSERT_TRUE(whole) << whole.message();
    auto build = GradientBuild::begin(**scalar);
    ASSERT_TRUE(build) << build.message();
    EXPECT_EQ((*build)->boxes(), 4);
    EXPECT_EQ((*build)->memoryBytes(), (*whole)->memoryBytes());
    int calls = 0;
    while (!(*build)->done() && calls < 100) {
        ASSERT_TRUE((*build)->advance(programs, **scalar, GradientBuild::Clock::now()));
        ++calls;
        EXPECT_DOUBLE_EQ((*build)->progress(), calls / 4.0);
    }
    EXPECT_EQ(calls, 4);  // one box per call past its deadline
    auto stepped = (*build)->finish();
    ASSERT_TRUE(stepped);
    EXPECT_EQ((*build)->memoryBytes(), 0u);
    EXPECT_EQ(readRgba16(stepped->texture(), volume.dims),
              readRgba16((*whole)->texture(), volume.dims));
}

// The scalar texture of 16-bit data holds normalisedTexel of every voxel
// (its upload maps them through a table of the 65536 values), with negative
// values for int16.
TEST(GradientSteps, SixteenBitTexelsAreTheNormalisedVoxels) {
    sharedRenderer();  // the GL context
    for (ScalarType type : {ScalarType::Int16, ScalarType::UInt16}) {
        Volume volume(glm::ivec3(37, 29, 11), type);
        for (int z = 0; z < 11; ++z)
            for (int y = 0; y < 29; ++y)
                for (int x = 0; x < 37; ++x)
                    volume.setValue(x, y, z,
                                    ((x * 7919 + y * 104729 + z * 15485863) % 5000) -
                                        (type == ScalarType::Int16 ? 1024 : 0));
        auto texture = VolumeTexture::create(volume);
        ASSERT_TRUE(texture) << texture.message();
        std::vector<std::uint16_t> texels(volume.voxelCount());
        glPixelStorei(GL_PACK_ALIGNMENT, 1);  // rows of 37 texels
        glGetTextureImage((*texture)->texture().id(), 0, GL_RED, GL_UNSIGNED_SHORT,
                          static_cast<GLsizei>(texels.size() * 2), texels.data());
        glPixelStorei(GL_PACK_ALIGNMENT, 4);  // GL's default, as the readbacks expect
        const ValueRange range = volume.valueRange();
        int mismatches = 0;
        std::size_t i = 0;
        for (int z = 0; z < 11; ++z)
            for (int y = 0; y < 29; ++y)
                for (int x = 0; x < 37; ++x, ++i)
                    mismatches += texels[i] != normalisedTexel(volume.valueAt(x, y, z), range);
        EXPECT_EQ(mismatches, 0) << scalarTypeName(type);
        EXPECT_LT(range.min, type == ScalarType::Int16 ? 0.0 : 1.0);
    }
}

// Above GRADIENT_STEPS_MIN_VOXELS: 257^3 int16.
std::shared_ptr<const Volume> largeVolume() {
    static auto volume = std::make_shared<const Volume>(test::sheppLoganInt16(257));
    return volume;
}

Scene stepsScene() {
    Scene scene = makeScene(largeVolume(), "generic", "phong", 48);
    scene.settings.stepVoxels = 2.0f;  // the frames are not what is measured
    sharedRenderer().cache().eraseWithPrefix(StructureKey::volumePrefix(scene.volumeId));
    return scene;
}

TEST(GradientSteps, ALargeVolumesFramesTakeItOnTheFlyUntilItIsBuilt) {
    static_assert(GRADIENT_STEPS_MIN_VOXELS < 257u * 257u * 257u);
    Scene scene = stepsScene();
    scene.settings.structureBudgetMs = TINY_BUDGET_MS;
    const Frame first = renderOk(scene);
    ASSERT_GT(countForeground(first), 200);
    EXPECT_EQ(statOf(first, "gradientOnTheFly"), 1.0);
    EXPECT_EQ(statOf(first, "samples"), 1.0);
    EXPECT_EQ(statOf(first, "converged"), 0.0);
    double last = statOf(first, "gradientBuildProgress");
    EXPECT_GT(last, 0.0);
    EXPECT_LT(last, 1.0);
    // A later pass of a final frame only builds.
    scene.imageOnBatchEnd = true;
    const Frame pass = renderOk(scene);
    EXPECT_TRUE(pass.rgba.empty());
    EXPECT_EQ(statOf(pass, "structureOnly"), 1.0);
    EXPECT_GT(statOf(pass, "gradientBuildProgress"), last);
    scene.imageOnBatchEnd = false;
    Frame frame;
    int building = 0;
    for (int i = 0; i < 1000; ++i) {
        frame = renderOk(scene);
        if (statOf(frame, "gradientOnTheFly") == 0.0) break;
        ++building;
        const double progress = statOf(frame, "gradientBuildProgress");
        EXPECT_GT(progress, last);
        last = progress;
    }
    EXPECT_GE(building, 10);  // 65 slabs of 4 slices, one box each per frame
    ASSERT_EQ(statOf(frame, "gradientOnTheFly"), 0.0) << "not built after 1000 frames";
    EXPECT_EQ(statOf(frame, "samples"), -1.0);  // an ordinary frame again
    EXPECT_EQ(statOf(frame, "gradientBuildProgress"), -1.0);
    // The gradient taken on the fly meanwhile is the stored one's image
    // (GradientSourceGLTest's tolerance for 16-bit data).
    const auto d = compareFrames(first, frame, 8);
    EXPECT_LE(d.meanAbs, 0.05);
    EXPECT_LE(d.maxAbs, 2);
    // Built whole (no budget): the same frame, to the bit.
    Scene whole = stepsScene();
    const Frame expected = renderOk(whole);
    EXPECT_EQ(statOf(expected, "gradientOnTheFly"), 0.0);
    EXPECT_EQ(compareFrames(frame, expected).maxAbs, 0);
}

}  // namespace
}  // namespace obscura
