// The baseline ray caster: golden images, invariants of the optimisations
// (skipping, termination, step), geometry (clip, projection, spacing) and
// edge cases (tiny volumes, camera inside, empty and opaque TFs).
#include <filesystem>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/render/StructureKey.h"
#include "obscura/volume/DemoVolumes.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::renderOk;
using test::sharedRenderer;

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

std::shared_ptr<const Volume> cornell() {
    static auto volume = std::make_shared<const Volume>(makeCornellBox(64));
    return volume;
}

TEST(RaycastGLTest, PhantomPhongMatchesGolden) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    EXPECT_EQ(checkGolden("phantom_phong", renderOk(scene)), "");
}

TEST(RaycastGLTest, PhantomEmissionAbsorptionMatchesGolden) {
    Scene scene = makeScene(phantom(), "generic", "emission-absorption");
    EXPECT_EQ(checkGolden("phantom_ea", renderOk(scene)), "");
}

TEST(RaycastGLTest, CornellPhongMatchesGolden) {
    Scene scene = makeScene(cornell(), "cornell", "phong");
    // The open front is at z = 0, so look from -z.
    scene.camera = Camera::orbit(180.0f, 10.0f, 2.4f, scene.boundingRadius());
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::normalize(glm::vec3(0.4f, -0.6f, 1.0f));
    EXPECT_EQ(checkGolden("cornell_phong", renderOk(scene)), "");
}

TEST(RaycastGLTest, OrthographicClippedMatchesGolden) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    scene.camera = Camera::orbit(90.0f, 0.0f, 3.0f, scene.boundingRadius());
    scene.camera.projection = Projection::Orthographic;
    scene.settings.clipPlane = glm::vec4(1.0f, 0.0f, 0.0f, -0.5f);  // keep x >= 0.5
    scene.settings.clipMin = glm::vec3(0.0f, 0.1f, 0.0f);
    EXPECT_EQ(checkGolden("phantom_ortho_clipped", renderOk(scene)), "");
}

TEST(RaycastGLTest, EmptySpaceSkippingLeavesImageUnchanged) {
    for (const char* method : {"emission-absorption", "phong"}) {
        Scene scene = makeScene(phantom(), "ct-bone", method, 96);
        const Frame with = renderOk(scene);
        scene.settings.emptySpaceSkipping = false;
        const Frame without = renderOk(scene);
        const auto d = compareFrames(with, without, 1);
        EXPECT_LE(d.maxAbs, 1) << method;
        EXPECT_GT(countForeground(with), 200) << method;
    }
}

TEST(RaycastGLTest, SkippingActuallySkipsForSparseTf) {
    Scene scene = makeScene(phantom(), "ct-bone", "emission-absorption");
    ASSERT_TRUE(sharedRenderer().render(scene));
    bool found = false;
    for (const CacheEntryInfo& e : sharedRenderer().cache().entries())
        if (e.key.find("occupancy") != std::string::npos) found = true;
    EXPECT_TRUE(found);
}

TEST(RaycastGLTest, AClosedVolumesStructuresAreErasedByTheNextFrame) {
    auto closing = std::make_shared<const Volume>(makeSheppLoganPhantom(24));
    Scene first = makeScene(closing, "generic", "phong");
    const std::string prefix = StructureKey::volumePrefix(first.volumeId);
    auto entriesOf = [&] {
        int n = 0;
        for (const CacheEntryInfo& e : sharedRenderer().cache().entries())
            n += e.key.starts_with(prefix);
        return n;
    };
    renderOk(first);
    EXPECT_GE(entriesOf(), 3);  // scalar, gradient, bricks, occupancy
    first.volume.reset();
    closing.reset();            // the last holder lets go: the volume is closed
    EXPECT_GE(entriesOf(), 3);  // nothing erased until the renderer runs
    renderOk(makeScene(phantom(), "generic", "phong"));
    EXPECT_EQ(entriesOf(), 0);
}

TEST(RaycastGLTest, EarlyTerminationChangesLittle) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    const Frame with = renderOk(scene);
    scene.settings.earlyTermination = false;
    const Frame without = renderOk(scene);
    EXPECT_LE(compareFrames(with, without).meanAbs, 1.0);
}

TEST(RaycastGLTest, OpacityCorrectionMakesStepSizeInvariant) {
    Scene scene = makeScene(phantom(), "generic", "emission-absorption");
    scene.settings.stepVoxels = 0.25f;
    const Frame fine = renderOk(scene);
    scene.settings.stepVoxels = 1.0f;
    const Frame coarse = renderOk(scene);
    EXPECT_LE(compareFrames(fine, coarse).meanAbs, 2.0);
    // Without correction a 4x step would brighten/darken visibly: check the
    // correction matters by comparing against an uncorrected table.
    EXPECT_LT(correctOpacity(0.1, 4.0), 0.4 + 1e-9);
    EXPECT_GT(correctOpacity(0.1, 4.0), 0.1);
}

TEST(RaycastGLTest, JitterVariesOnlyNoise) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    scene.settings.frameIndex = 1;
    const Frame a = renderOk(scene);
    scene.settings.frameIndex = 2;
    const Frame b = renderOk(scene);
    const auto d = compareFrames(a, b);
    EXPECT_GT(d.maxAbs, 0);  // jitter moves samples
    EXPECT_LE(d.meanAbs, 2.0);
}

TEST(RaycastGLTest, EmptyTransferFunctionShowsBackground) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    auto tf =
        TransferFunction::fromPoints({{0.0, glm::vec4(1, 1, 1, 0)}, {1.0, glm::vec4(1, 1, 1, 0)}});
    ASSERT_TRUE(tf);
    scene.transferFunction = *tf;
    scene.settings.background = glm::vec4(0.2f, 0.3f, 0.4f, 1.0f);
    EXPECT_EQ(countForeground(renderOk(scene), glm::vec3(0.2f, 0.3f, 0.4f)), 0);
}

TEST(RaycastGLTest, OpaqueTransferFunctionFillsTheBoxSilhouette) {
    Scene scene = makeScene(phantom(), "generic", "emission-absorption");
    auto tf =
        TransferFunction::fromPoints({{0.0, glm::vec4(1, 0, 0, 1)}, {1.0, glm::vec4(1, 0, 0, 1)}});
    ASSERT_TRUE(tf);
    scene.transferFunction = *tf;
    scene.camera = Camera::orbit(0.0f, 0.0f, 2.0f, scene.boundingRadius());
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 2.0f * scene.boxSize().y;  // box covers the middle half
    const Frame frame = renderOk(scene);
    // The cube's face covers 1/4 of the image; opaque red there, black elsewhere.
    const int foreground = countForeground(frame);
    EXPECT_NEAR(foreground, 64 * 64 / 4, 64);
    const std::size_t centre = (32 * 64 + 32) * 4;
    EXPECT_EQ(frame.rgba[centre], 255);
    EXPECT_EQ(frame.rgba[centre + 1], 0);
}

TEST(RaycastGLTest, AnisotropicSpacingStretchesTheImage) {
    Volume v = makeSheppLoganPhantom(32);
    Volume stretched = v;
    stretched.spacing = glm::dvec3(1.0, 3.0, 1.0);
    auto tf =
        TransferFunction::fromPoints({{0.0, glm::vec4(1, 1, 1, 1)}, {1.0, glm::vec4(1, 1, 1, 1)}});
    ASSERT_TRUE(tf);
    auto extentY = [&](const Volume& vol) {
        Scene scene =
            makeScene(std::make_shared<const Volume>(vol), "generic", "emission-absorption");
        scene.transferFunction = *tf;
        scene.camera = Camera::orbit(0.0f, 0.0f, 3.0f, 40.0f);
        scene.camera.projection = Projection::Orthographic;
        scene.camera.orthoHeight = 120.0f;
        const Frame f = renderOk(scene);
        int rows = 0;
        for (int y = 0; y < f.height; ++y)
            if (f.rgba[(static_cast<std::size_t>(y) * 64 + 32) * 4] > 0) ++rows;
        return rows;
    };
    const int plain = extentY(v);
    const int tall = extentY(stretched);
    EXPECT_NEAR(plain, 64 * 32 / 120, 2);
    EXPECT_NEAR(tall, 64 * 96 / 120, 2);
}

TEST(RaycastGLTest, CameraInsideTheVolumeSeesAroundIt) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 5.0f);
    scene.camera.target = glm::vec3(0.0f, 0.0f, -10.0f);
    scene.camera.fovYDegrees = 90.0f;
    EXPECT_GT(countForeground(renderOk(scene)), 64 * 64 / 4);
}

TEST(RaycastGLTest, DegenerateVolumesRender) {
    for (glm::ivec3 dims : {glm::ivec3(1, 1, 1), glm::ivec3(1, 16, 16), glm::ivec3(16, 16, 1)}) {
        Volume v(dims, ScalarType::UInt8);
        for (int i = 0; i < static_cast<int>(v.voxelCount()); ++i)
            v.voxels[static_cast<std::size_t>(i)] = std::byte{200};
        v.voxels[0] = std::byte{10};
        for (const char* method : {"emission-absorption", "phong"}) {
            Scene scene = makeScene(std::make_shared<const Volume>(v), "generic", method);
            // A single voxel has a zero value range: every f maps to 0, so
            // use a TF that is visible there.
            scene.transferFunction = *TransferFunction::fromPoints(
                {{0.0, glm::vec4(1, 1, 1, 0.5)}, {1.0, glm::vec4(1, 1, 1, 0.5)}});
            auto frame = sharedRenderer().render(scene);
            ASSERT_TRUE(frame) << frame.message();
            EXPECT_GT(countForeground(*frame), 0) << dims.x << "x" << dims.y << "x" << dims.z;
        }
    }
}

TEST(RaycastGLTest, BadScenesAreRejectedWithAReason) {
    Scene scene = makeScene(phantom(), "generic", "phong");
    scene.viewport = {100000, 10};
    auto r = sharedRenderer().render(scene);
    ASSERT_FALSE(r);
    EXPECT_NE(r.message().find("viewport"), std::string::npos);

    scene = makeScene(phantom(), "generic", "phong");
    scene.camera.eye.x = std::nanf("");
    r = sharedRenderer().render(scene);
    ASSERT_FALSE(r);
    EXPECT_NE(r.message().find("finite"), std::string::npos);

    scene = makeScene(phantom(), "generic", "no-such-method");
    r = sharedRenderer().render(scene);
    ASSERT_FALSE(r);
    EXPECT_NE(r.message().find("phong"), std::string::npos);  // lists the valid ones

    scene = makeScene(phantom(), "generic", "phong");
    ASSERT_FALSE(scene.parameters.set(sharedRenderer().findMethod("phong")->parameters(),
                                      "shininess", {1e9}));
}

TEST(RaycastGLTest, EverySharedDatasetRendersNonBlank) {
    const std::filesystem::path dir(OBSCURA_DATA_DIR);
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
    int rendered = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string name = entry.path().filename().string();
        // Detached data halves are loaded through their headers.
        if (name == "MANIFEST.md" || name == "HeadMRVolume.raw" || name == "tooth.raw") continue;
        auto volume = loadVolume(entry.path());
        ASSERT_TRUE(volume) << volume.message();
        Scene scene = makeScene(std::make_shared<const Volume>(std::move(*volume)), "generic");
        const Frame frame = renderOk(scene);
        EXPECT_GT(countForeground(frame), 64 * 64 / 50) << name;
        ++rendered;
    }
    EXPECT_GE(rendered, 12);
}

}  // namespace
}  // namespace obscura
