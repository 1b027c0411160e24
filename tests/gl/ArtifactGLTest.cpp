// Issue 18: the visible artifacts of the default images on real CT, one
// test per fixed artifact. CT_pitch (175 x 248 x 58 uint8, 0.81 x 0.81 x
// 2.4 mm) with the CT bone preset at 256 x 256, light from (0.6, -0.6,
// -0.5), the evaluation's camera. Measure: the band ratio
// (bandEnergyRatio, docs/methods/evaluation.md "Banding"): RMS of the
// 2-16 px band-pass of the display luma over the pixels the reference
// covers, relative to the converged reference-light's own. Terraces, rings
// and speckle the reference lacks raise it; 1 is the reference's own
// structure (its faint slice terraces included). dsat3d is an AO method: its
// case compares with reference-ao by FLIP (the band ratio does not separate
// its fix, docs/methods/dsat3d.md).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "GlTestSupport.h"
#include "obscura/eval/Banding.h"
#include "obscura/eval/DisplayImage.h"
#include "obscura/eval/Flip.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura::test {
namespace {

constexpr int SIZE = 256;

std::shared_ptr<const Volume> ctPitch() {
    static std::shared_ptr<const Volume> volume = [] {
        const std::filesystem::path path =
            std::filesystem::path(OBSCURA_DATA_DIR) / "CT_pitch.nii.gz";
        std::shared_ptr<const Volume> loaded;
        if (auto v = loadVolume(path)) loaded = std::make_shared<const Volume>(std::move(*v));
        return loaded;
    }();
    return volume;
}

Scene ctPitchScene(const std::string& method) {
    Scene scene = makeScene(ctPitch(), "ct-bone", method, SIZE);
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::vec3(0.6f, -0.6f, -0.5f);
    scene.settings.frameIndex = 0;  // the server's final frames
    return scene;
}

// reference-light at 64 samples per pixel (step 0.25 voxel, as the
// evaluation's scene), rendered until every pixel has them (about 15 s on
// llvmpipe), once for all the cases.
const Frame& reference() {
    static const Frame frame = [] {
        Scene scene = ctPitchScene("reference-light");
        scene.settings.stepVoxels = 0.25f;
        setParameter(scene, "samplesPerFrame=8");
        setParameter(scene, "samples=64");
        Frame last;
        for (int i = 0; i < 4 * SIZE; ++i) {
            last = renderOk(scene);
            const auto done = last.stats.find("converged");
            if (last.rgba.empty() || (done != last.stats.end() && done->second >= 1.0)) break;
        }
        return last;
    }();
    return frame;
}

double bandRatio(const Frame& frame) {
    const Frame& ref = reference();
    const ImageView refView{ref.width, ref.height, ref.rgba.data()};
    const ImageView testView{frame.width, frame.height, frame.rgba.data()};
    return bandEnergyRatio(displayLuma(displayImage(testView)), displayLuma(displayImage(refView)),
                           coveredPixels(refView, glm::vec3(0.0f)), frame.width, frame.height);
}

// Renders `method` at its defaults and returns its band ratio.
double defaultBandRatio(const std::string& method) {
    const Frame frame = renderOk(ctPitchScene(method));
    const double ratio = bandRatio(frame);
    std::printf("%s on CT_pitch %dx%d: band ratio %.3f\n", method.c_str(), SIZE, SIZE, ratio);
    return ratio;
}

// reference-ao as the evaluation's AO scene (radius 12 voxels of the
// smallest spacing, hemisphere, first hit at 0.5) at 64 samples per pixel,
// AO_SIZE^2, rendered until finished, once.
constexpr int AO_SIZE = 128;

Scene ctPitchAoScene(const std::string& method) {
    Scene scene = makeScene(ctPitch(), "ct-bone", method, AO_SIZE);
    scene.settings.frameIndex = 0;
    return scene;
}

const Frame& referenceAo() {
    static const Frame frame = [] {
        Scene scene = ctPitchAoScene("reference-ao");
        scene.settings.stepVoxels = 0.25f;
        setParameter(scene, "radius=12");
        setParameter(scene, "domain=hemisphere");
        setParameter(scene, "samplesPerFrame=16");
        setParameter(scene, "samples=64");
        Frame last;
        for (int i = 0; i < 4 * AO_SIZE; ++i) {
            last = renderOk(scene);
            const auto done = last.stats.find("converged");
            if (last.rgba.empty() || (done != last.stats.end() && done->second >= 1.0)) break;
        }
        return last;
    }();
    return frame;
}

// Mean FLIP (67 pixels per degree) of `frame` against reference-ao.
double aoFlip(const Frame& frame) {
    const Frame& ref = referenceAo();
    return meanFlip(displayImage(ImageView{ref.width, ref.height, ref.rgba.data()}),
                    displayImage(ImageView{frame.width, frame.height, frame.rgba.data()}));
}

#define REQUIRE_CT_PITCH()                                                       \
    do {                                                                         \
        if (!ctPitch()) GTEST_SKIP() << "no CT_pitch.nii.gz in the data folder"; \
        ASSERT_FALSE(reference().rgba.empty());                                  \
        ASSERT_EQ(reference().stats.at("converged"), 1.0);                       \
    } while (false)

}  // namespace

// The reference's own structure is 1. lightvol's illumination cells were
// resolution x the voxels per axis: 4.8 mm along CT_pitch's 2.4 mm slices
// against 1.6 mm across them, and the trilinear lookup of those long cells
// drew concentric shadow bands over the skull (band ratio 1.16 here, FLIP
// 0.256); cells of one size in mm (isotropicCells) give 1.02 (FLIP 0.180).
// The bound lies between (docs/methods/lightvol.md).
TEST(ArtifactGLTest, LightvolShadowBandsStayNearTheReference) {
    REQUIRE_CT_PITCH();
    EXPECT_LT(defaultBandRatio("lightvol"), 1.08);
}

// mdos lit each slab between two slices by the light reaching its front
// plane, as if the slab did not shade itself: with CT bone's steep opacity
// at step 0.5 voxel and this light 70 degrees off the view axis the lit
// skull was 15 % too bright in display luma, and with it every 2-16 px
// structure, the slice terraces included (band ratio 1.138 here).
// Attenuating the light inside the slab (inSlabLight, docs/methods/mdos.md
// "Light inside the slab") gives 0.947; the bounds lie between and below.
TEST(ArtifactGLTest, MdosSlabsShadeThemselves) {
    REQUIRE_CT_PITCH();
    const double ratio = defaultBandRatio("mdos");
    EXPECT_LT(ratio, 1.07);
    EXPECT_GT(ratio, 0.90);  // nor does it lose the reference's structure
}

// dsat3d's octants were r voxels on every axis (28.8 mm deep along
// CT_pitch's slices against 9.7 mm across, reference-ao's radius) and split
// at the voxel face nearest the shaded point: dark patches with staircase
// edges over the lower skull and a step per slice. Octants that are cubes
// in mm with faces that follow the point along the thick axis
// (docs/methods/dsat3d.md "Blotches") bring it closer to reference-ao. The
// band ratio cannot tell the two apart (1.218 against 1.207 at 256^2: the
// blotches left are the method's own and tens of pixels wide), so this
// asserts FLIP, which sees the patches.
// (With the paper's density table, the octants' change as first measured.)
TEST(ArtifactGLTest, Dsat3dOctantsFollowTheSpacing) {
    if (!ctPitch()) GTEST_SKIP() << "no CT_pitch.nii.gz in the data folder";
    ASSERT_FALSE(referenceAo().rgba.empty());
    ASSERT_EQ(referenceAo().stats.at("converged"), 1.0);
    Scene scene = ctPitchAoScene("dsat3d");
    setParameter(scene, "table=density");
    const double flip = aoFlip(renderOk(scene));
    Scene old = scene;
    setParameter(old, "octantShape=voxels");
    setParameter(old, "octantFaces=voxel");
    const double flipOld = aoFlip(renderOk(old));
    std::printf(
        "dsat3d (density table) on CT_pitch %dx%d against reference-ao: FLIP %.4f (voxel "
        "octants %.4f)\n",
        AO_SIZE, AO_SIZE, flip, flipOld);
    EXPECT_LT(flip, 0.345);  // 0.327 now, 0.364 with voxel octants (the previous code)
}

// What was left were soft blotches tens of pixels wide: the paper applies
// the TF to each octant's mean density, and through CT bone's steep ramp an
// octant whose mean is just above it is opaque, just below transparent.
// The opacity table (table=opacity, the default) sums each voxel's opacity,
// so an octant's opacity is the mean of the opacity (docs/methods/dsat3d.md
// "The opacity table"). FLIP sees the blotches, as above.
TEST(ArtifactGLTest, Dsat3dOpacityTableRemovesTheBlotches) {
    if (!ctPitch()) GTEST_SKIP() << "no CT_pitch.nii.gz in the data folder";
    ASSERT_FALSE(referenceAo().rgba.empty());
    const double flip = aoFlip(renderOk(ctPitchAoScene("dsat3d")));
    Scene density = ctPitchAoScene("dsat3d");
    setParameter(density, "table=density");
    const double flipDensity = aoFlip(renderOk(density));
    std::printf("dsat3d on CT_pitch %dx%d against reference-ao: FLIP %.4f (density table %.4f)\n",
                AO_SIZE, AO_SIZE, flip, flipDensity);
    EXPECT_LT(flip, 0.26);  // 0.220 now, 0.327 with the density table (the previous default)
}

}  // namespace obscura::test
