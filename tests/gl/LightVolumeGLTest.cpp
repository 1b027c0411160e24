// lightvol (ropinski2010, docs/methods/lightvol.md): face choice and blend
// weights, Beer-Lambert transmittance in the illumination volume, a blocker's
// hard shadow, no rebuild on camera moves, smooth axis flips with face
// blending, and golden images.
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/gpu/SoftwareRasteriser.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/lighting/IlluminationVolume.h"
#include "render/lighting/LightVolumeLevel.h"
#include "render/methods/LightVolumeMethod.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::shapeVolume;
using test::sharedRenderer;
using test::statOf;
using test::stepTf;

// A lightvol scene on a fixed grid (`resolution`): levelFromImage's
// default, on, follows the image and so would change the grids these
// tests assert on. ImageLevelsAreKeptPerLevel tests the level.
Scene lightvolScene(std::shared_ptr<const Volume> volume, int size) {
    Scene scene = makeScene(std::move(volume), "generic", "lightvol", size);
    setParameter(scene, "levelFromImage=off");
    return scene;
}

Scene topScene(std::shared_ptr<const Volume> volume, float tau, glm::vec3 lightTravel) {
    Scene scene = lightvolScene(std::move(volume), 48);
    scene.transferFunction = stepTf(tau);
    scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    scene.camera.target = glm::vec3(0.0f);
    scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
    scene.camera.projection = Projection::Orthographic;
    scene.camera.orthoHeight = 32.0f;
    scene.light.type = LightType::Directional;
    scene.light.direction = lightTravel;
    return scene;
}

std::shared_ptr<IlluminationVolume> illuminationOf(const Scene& scene) {
    const std::string key =
        LightVolumeMethod::illuminationKey(scene, sharedRenderer().cache().budgetBytes());
    return std::dynamic_pointer_cast<IlluminationVolume>(sharedRenderer().cache().lookup(key));
}

TEST(LightVolumeAxes, HeadOnLightUsesOneFace) {
    LightVolumeInputs in;
    in.travel = glm::vec3(0.0f, 0.0f, -1.0f);
    const auto axes = choosePropagationAxes(in, glm::vec3(32.0f));
    ASSERT_EQ(axes.size(), 1u);  // a1 = 0 at the face centre
    EXPECT_EQ(axes[0].axis, 2);
    EXPECT_EQ(axes[0].sign, -1);
    EXPECT_FLOAT_EQ(axes[0].weight, 1.0f);
}

TEST(LightVolumeAxes, BlendWeightsFollowTheAngles) {
    LightVolumeInputs in;
    in.travel = glm::normalize(glm::vec3(0.5f, 0.0f, -1.0f));
    const auto axes = choosePropagationAxes(in, glm::vec3(32.0f));
    ASSERT_EQ(axes.size(), 2u);
    EXPECT_EQ(axes[0].axis, 2);
    EXPECT_EQ(axes[1].axis, 0);
    EXPECT_EQ(axes[1].sign, 1);
    // In the xz plane the two angles add to pi/2, so the raw weights
    // 1 - 2 acos(.)/pi already sum to 1: a0 = 1 - 2 atan(0.5)/pi.
    const float a0 = 1.0f - 2.0f * std::atan(0.5f) / std::numbers::pi_v<float>;
    EXPECT_NEAR(axes[0].weight, a0, 1e-5f);
    EXPECT_NEAR(axes[0].weight + axes[1].weight, 1.0f, 1e-6f);
    // At 45 degrees both faces count equally: no jump when the axis flips.
    in.travel = glm::normalize(glm::vec3(1.0f, 0.0f, -1.0f));
    const auto flip = choosePropagationAxes(in, glm::vec3(32.0f));
    ASSERT_EQ(flip.size(), 2u);
    EXPECT_NEAR(flip[0].weight, 0.5f, 1e-5f);
    in.blendFaces = false;
    EXPECT_EQ(choosePropagationAxes(in, glm::vec3(32.0f)).size(), 1u);
}

// CT_pitch's grid: 175 x 248 x 58 voxels of 0.8125 x 0.8125 x 2.397 mm. Per
// voxel, resolution 0.5 gives cells 3x longer along the slices (4.8 mm);
// isotropic cells are 1.625 mm on every axis. Beyond 4:1 anisotropy the
// cell count is capped at 4x the per-voxel grid, every axis coarsened alike.
TEST(LightVolumeAxes, IsotropicCellsFollowTheSpacing) {
    const glm::ivec3 dims(175, 248, 58);
    const glm::vec3 box = glm::vec3(dims) * glm::vec3(0.8125f, 0.8125f, 2.397f);
    EXPECT_EQ(illuminationDims(dims, box, 0.5f, false), glm::ivec3(88, 124, 29));
    EXPECT_EQ(illuminationDims(dims, box, 0.5f, true), glm::ivec3(88, 124, 86));
    // Isotropic data: the same grid either way.
    const glm::ivec3 cube(64);
    EXPECT_EQ(illuminationDims(cube, glm::vec3(64.0f), 0.5f, true),
              illuminationDims(cube, glm::vec3(64.0f), 0.5f, false));
    // 16:1 slices: capped.
    const glm::ivec3 thin(64, 64, 8);
    const glm::ivec3 capped = illuminationDims(thin, glm::vec3(64.0f, 64.0f, 128.0f), 0.5f, true);
    const double perVoxelCells = 32.0 * 32.0 * 4.0;
    EXPECT_LE(double(capped.x) * capped.y * capped.z, 4.0 * perVoxelCells * 1.1);
    EXPECT_EQ(capped.x, capped.y);
    EXPECT_NEAR(double(capped.z) / capped.x, 2.0, 0.1);
}

// levelFromImage: a pixel's width at the volume's centre, and the finest
// ladder level whose cells are at least that wide. CT_pitch's smallest
// spacing is 0.8125 mm: at 0.5 mm per pixel cells of 0.81 mm (level 1) are
// wider than a pixel; at 1.2 mm per pixel level 1/2 (1.625 mm); at 5 mm the
// coarsest, 1/8. A 512^3 volume at level 1 would exceed 2^24 cells.
TEST(LightVolumeAxes, ImageLevelFollowsThePixelAndTheBudget) {
    Camera ortho;
    ortho.projection = Projection::Orthographic;
    ortho.orthoHeight = 256.0f;
    EXPECT_FLOAT_EQ(pixelFootprintMm(ortho, {512, 512}), 0.5f);
    Camera perspective;
    perspective.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    perspective.target = glm::vec3(0.0f);
    perspective.fovYDegrees = 90.0f;
    EXPECT_NEAR(pixelFootprintMm(perspective, {200, 100}), 2.0f, 1e-4f);  // 200 mm over 100 rows

    const glm::ivec3 dims(175, 248, 58);
    const glm::dvec3 spacing(0.8125, 0.8125, 2.397);
    const glm::vec3 box = glm::vec3(dims) * glm::vec3(spacing);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 0.5f), 1.0f);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 0.8125f), 1.0f);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 1.2f), 0.5f);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 2.0f), 0.25f);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 50.0f), 0.125f);
    const glm::ivec3 big(512);
    EXPECT_EQ(imageLevelResolution(big, glm::vec3(256.0f), glm::dvec3(0.5), true, 0.1f), 0.5f);

    // The GPU budget: the level's volume within a quarter of it. At the
    // default 1024 MB the fixed cap (2^24 cells) binds first. CT_pitch at
    // level 1 has 7.4 M cells (28 MiB as RGBA8): 64 MB (a quarter, 4 M
    // cells) gives 1/2 (0.94 M cells), 8 MB (0.5 M cells) 1/4 (0.12 M).
    constexpr std::size_t MB = std::size_t{1} << 20;
    EXPECT_EQ(imageLevelCellCap(1024 * MB, 4.0), MAX_IMAGE_LEVEL_CELLS);
    EXPECT_EQ(imageLevelCellCap(64 * MB, 4.0), 4.0 * MB);
    EXPECT_EQ(imageLevelCellCap(64 * MB, 8.0), 2.0 * MB);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 0.5f, imageLevelCellCap(64 * MB, 4.0)),
              0.5f);
    EXPECT_EQ(imageLevelResolution(dims, box, spacing, true, 0.5f, imageLevelCellCap(8 * MB, 4.0)),
              0.25f);
}

// The faces the light enters through: those a directional light's travel
// points into (none parallel to it), those a point light lies beyond.
TEST(LightVolumeAxes, LightEntersThroughTheFacesItFaces) {
    LightVolumeInputs in;
    in.travel = glm::normalize(glm::vec3(1.0f, 0.0f, -0.5f));
    EntryFaces faces = lightEntryFaces(in, glm::vec3(32.0f));
    EXPECT_EQ(faces.low, glm::bvec3(true, false, false));
    EXPECT_EQ(faces.high, glm::bvec3(false, false, true));
    in.pointLight = true;
    in.position = glm::vec3(40.0f, 0.0f, 0.0f);  // beyond +x, within y and z
    faces = lightEntryFaces(in, glm::vec3(32.0f));
    EXPECT_EQ(faces.low, glm::bvec3(false));
    EXPECT_EQ(faces.high, glm::bvec3(true, false, false));
}

TEST(LightVolumeAxes, PointLightInsideIsProjectedOntoF0) {
    LightVolumeInputs in;
    in.pointLight = true;
    in.blendFaces = false;
    in.position = glm::vec3(2.0f, 3.0f, 10.0f);  // inside a 32 mm cube, nearest the +z face
    const auto axes = choosePropagationAxes(in, glm::vec3(32.0f));
    ASSERT_EQ(axes.size(), 1u);
    EXPECT_EQ(axes[0].axis, 2);
    EXPECT_EQ(axes[0].sign, -1);  // travels away from +z
    EXPECT_FLOAT_EQ(axes[0].lightPosition.z, 16.0f);
    EXPECT_FLOAT_EQ(axes[0].lightPosition.x, 2.0f);
    // Outside the volume the position is kept.
    in.position = glm::vec3(0.0f, 0.0f, 80.0f);
    EXPECT_FLOAT_EQ(choosePropagationAxes(in, glm::vec3(32.0f))[0].lightPosition.z, 80.0f);
}

// A homogeneous slab (the 32^3 volume above an empty bottom layer, which
// keeps the value range non-degenerate; opacity tau per voxel) lit
// along its normal: T at depth d below the entry face is (1 - tau)^d, and
// for an oblique light (1 - tau)^(d / cos). Tolerance: 3% relative + 0.002
// (RGBA16F stores each slice; the error compounds over 32 slices).
TEST(LightVolumeGL, HomogeneousSlabFollowsBeerLambert) {
    const glm::ivec3 dims(32);
    auto volume = shapeVolume(dims, [](int, int, int z) { return z >= 1; });
    const float tau = 0.08f;
    for (const glm::vec3 travel : {glm::vec3(0.0f, 0.0f, -1.0f), glm::vec3(0.5f, 0.0f, -1.0f)}) {
        Scene scene = topScene(volume, tau, travel);
        setParameter(scene, "resolution=1");
        setParameter(scene, "scattering=false");
        renderOk(scene);
        auto illumination = illuminationOf(scene);
        ASSERT_NE(illumination, nullptr);
        ASSERT_EQ(illumination->dims(), dims);
        const auto texels = illumination->readBack();
        const glm::vec3 w = glm::normalize(travel);
        const double cosine = -w.z;
        int checked = 0;
        for (int z = 2; z < 32; z += 3) {
            const double depth = 32.0 - (z + 0.5);  // voxel centre to the z = 32 face
            // Only voxels whose ray back to the light leaves through the top.
            const int x0 = static_cast<int>(std::ceil(depth * (w.x / -w.z))) + 2;
            for (int x = x0; x < 30; x += 5) {
                const double expected = std::pow(1.0 - tau, depth / cosine);
                const float actual = texels[static_cast<std::size_t>((z * 32 + 16) * 32 + x)].a;
                EXPECT_NEAR(actual, expected, 0.03 * expected + 0.002)
                    << "travel x " << travel.x << " voxel " << x << ",16," << z;
                ++checked;
            }
        }
        EXPECT_GT(checked, 20);
    }
}

// A wall (x 8..15, all y, z 10..15) over a floor (z 2..5), light travelling
// down and towards +x: the floor right of the wall (x 17..21) lies in its
// shadow, the floor further right (x 25..30) is lit. Phong shows no
// difference there (both floor patches face up).
TEST(LightVolumeGL, BlockerCastsHardShadow) {
    auto volume = shapeVolume(glm::ivec3(32), [](int x, int, int z) {
        return (z >= 2 && z <= 5) || (x >= 8 && x <= 15 && z >= 10 && z <= 15);
    });
    const glm::vec3 travel(0.6f, 0.0f, -0.8f);
    Scene scene = topScene(volume, 0.9f, travel);
    setParameter(scene, "specular=0");
    const Frame lit = renderOk(scene);

    // Mean red of pixel columns covering voxel columns [x0, x1] (1.5 px/mm).
    auto columnMean = [](const Frame& f, int x0, int x1) {
        return test::meanRedOverColumns(f, x0, x1, 32.0, 8);
    };
    const double shadowed = columnMean(lit, 17, 21);
    const double open = columnMean(lit, 25, 30);
    EXPECT_GT(open, 100.0);
    EXPECT_LT(shadowed, 0.25 * open) << "shadow " << shadowed << " lit " << open;

    // Behind the wall inside the illumination volume too.
    auto illumination = illuminationOf(scene);
    ASSERT_NE(illumination, nullptr);
    const auto texels = illumination->readBack();
    const glm::ivec3 d = illumination->dims();  // resolution 0.5: 16^3
    auto at = [&](int x, int y, int z) {
        return texels[static_cast<std::size_t>((z * d.y + y) * d.x + x)].a;
    };
    EXPECT_LT(at(9, 8, 3), 0.1f);   // floor at x ~19 mm
    EXPECT_GT(at(13, 8, 3), 0.6f);  // floor at x ~27 mm, above its own top layer

    Scene phong = scene;
    phong.method = "phong";
    phong.parameters = {};
    const Frame flat = renderOk(phong);
    EXPECT_GT(columnMean(flat, 17, 21), 0.8 * columnMean(flat, 25, 30));
}

// Camera moves reuse the illumination volume (the same object, no rebuild
// reported); light and TF changes rebuild it.
TEST(LightVolumeGL, CameraMoveDoesNotRebuild) {
    auto volume = shapeVolume(glm::ivec3(24), [](int x, int y, int z) {
        return std::abs(x - 12) + std::abs(y - 12) + std::abs(z - 12) < 9;
    });
    Scene scene = topScene(volume, 0.3f, glm::vec3(-0.3f, -0.2f, -1.0f));
    const Frame first = renderOk(scene);
    const auto built = illuminationOf(scene);
    ASSERT_NE(built, nullptr);
    EXPECT_EQ(statOf(first, "lightvolRebuilt"), 1.0);
    EXPECT_GT(statOf(first, "lightvolBuildMs"), 0.0);

    scene.camera = Camera::orbit(70.0f, -25.0f, 2.0f, scene.boundingRadius());
    const Frame moved = renderOk(scene);
    EXPECT_EQ(statOf(moved, "lightvolRebuilt"), 0.0);
    EXPECT_EQ(illuminationOf(scene), built);
    EXPECT_GT(compareFrames(first, moved).meanAbs, 1.0);  // the camera did move

    scene.light.direction = glm::vec3(0.4f, -0.2f, -1.0f);
    EXPECT_EQ(statOf(renderOk(scene), "lightvolRebuilt"), 1.0);
    const auto relit = illuminationOf(scene);
    EXPECT_NE(relit, built);

    scene.transferFunction = stepTf(0.5f);
    EXPECT_EQ(statOf(renderOk(scene), "lightvolRebuilt"), 1.0);
    EXPECT_NE(illuminationOf(scene), relit);
}

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

// The principal axis flips from z to x at 45 degrees. Over a sweep in 2
// degree steps, the frame-to-frame change across the flip (44 -> 46) minus
// the mean change of the other steps measures popping: with face blending
// it is smaller than without (where the whole illumination volume switches
// from one propagation to the other at once).
TEST(LightVolumeGL, FaceBlendingSmoothsTheAxisFlip) {
    auto popping = [&](bool blend) {
        std::vector<double> steps;
        Frame previous;
        for (int degrees = 40; degrees <= 50; degrees += 2) {
            const float a = glm::radians(static_cast<float>(degrees));
            Scene scene = lightvolScene(phantom(), 48);
            scene.light.type = LightType::Directional;
            scene.light.direction = glm::vec3(std::sin(a), 0.0f, -std::cos(a));
            setParameter(scene, blend ? "blendFaces=true" : "blendFaces=false");
            Frame frame = renderOk(scene);
            if (degrees > 40) steps.push_back(compareFrames(previous, frame).meanAbs);
            previous = std::move(frame);
        }
        const double others = (steps[0] + steps[1] + steps[3] + steps[4]) / 4.0;
        std::printf("blend %d steps %.3f %.3f [%.3f] %.3f %.3f\n", blend ? 1 : 0, steps[0],
                    steps[1], steps[2], steps[3], steps[4]);
        return steps[2] - others;
    };
    const double blended = popping(true);
    const double unblended = popping(false);
    // Measured on llvmpipe: about 0.047 unblended, under 0.01 blended (mean
    // |diff| in 0..255 units over a 48 px frame).
    EXPECT_GT(unblended, 0.02);  // the flip is visible without blending
    EXPECT_LT(blended, 0.5 * unblended);
}

// Chroma subsampling (g_cs = 2) keeps the transmittance at full resolution
// (Beer-Lambert as without it) and the chromaticity of a tinted slab close
// to the full-resolution one (opacity corrected for the longer steps).
TEST(LightVolumeGL, ChromaSubsamplingKeepsLuminanceAndChroma) {
    const glm::ivec3 dims(32);
    auto volume = shapeVolume(dims, [](int, int, int z) { return z >= 1; });
    Scene scene = topScene(volume, 0.08f, glm::vec3(0.0f, 0.0f, -1.0f));
    scene.transferFunction = stepTf(0.08f, glm::vec3(1.0f, 0.6f, 0.3f));
    setParameter(scene, "resolution=1");
    setParameter(scene, "compact=false");
    renderOk(scene);
    const auto full = illuminationOf(scene)->readBack();
    setParameter(scene, "chromaSubsampling=2");
    const Frame subsampledFrame = renderOk(scene);
    EXPECT_GT(statOf(subsampledFrame, "lightvolBuildBytes"), 0.0);
    const auto subsampled = illuminationOf(scene)->readBack();
    ASSERT_EQ(full.size(), subsampled.size());
    double chromaError = 0.0;
    int n = 0;
    for (int z = 2; z < 30; z += 3) {
        const double expected = std::pow(1.0 - 0.08, 32.0 - (z + 0.5));
        for (int x = 4; x < 28; x += 6) {
            const std::size_t i = static_cast<std::size_t>((z * 32 + 16) * 32 + x);
            EXPECT_NEAR(subsampled[i].a, expected, 0.03 * expected + 0.002) << z;
            chromaError +=
                std::abs(subsampled[i].g - full[i].g) + std::abs(subsampled[i].b - full[i].b);
            ++n;
        }
    }
    // The tint is strong (blue falls to ~0.3 within a few voxels): the two agree to a
    // few percent.
    EXPECT_LT(chromaError / (2.0 * n), 0.03);
}

// Chroma subsampling's build: temporaries shrink (R16F transmittance, the
// chroma at 1/g_cs^3 of the cells) and the cone-blurred passes run on fewer
// cells. The
// build times are printed for docs/methods/lightvol.md (median of 3, not
// asserted: the machine is shared).
TEST(LightVolumeGL, ChromaSubsamplingShrinksTheBuild) {
    auto buildOf = [&](int g, double& bytes) {
        std::vector<double> ms;
        for (int i = 0; i < 3; ++i) {
            Scene scene = lightvolScene(phantom(), 32);
            scene.light.type = LightType::Directional;
            scene.light.direction = glm::vec3(0.6f, -0.6f - 0.01f * static_cast<float>(i), -0.5f);
            setParameter(scene, "resolution=1");
            setParameter(scene, "chromaSubsampling=" + std::to_string(g));
            const Frame frame = renderOk(scene);
            EXPECT_EQ(statOf(frame, "lightvolRebuilt"), 1.0);
            ms.push_back(statOf(frame, "lightvolBuildMs"));
            bytes = statOf(frame, "lightvolBuildBytes");
        }
        std::sort(ms.begin(), ms.end());
        return ms[1];
    };
    double bytes1 = 0.0;
    double bytes2 = 0.0;
    const double ms1 = buildOf(1, bytes1);
    const double ms2 = buildOf(2, bytes2);
    std::printf(
        "lightvol build 64^3 at resolution 1, two faces: g_cs 1: %.1f ms %.0f KiB, "
        "g_cs 2: %.1f ms %.0f KiB\n",
        ms1, bytes1 / 1024.0, ms2, bytes2 / 1024.0);
    // Two faces of 64^3 RGBA16F; subsampled: two of 64^3 R16F transmittance
    // and two of 32^3 RGBA16F chroma (3 B per cell instead of 8).
    EXPECT_EQ(bytes1, 2.0 * 64 * 64 * 64 * 8);
    EXPECT_EQ(bytes2, 2.0 * (64 * 64 * 64 * 2 + 32 * 32 * 32 * 8));
}

// The eye pass: redone on a camera move only (the light volume stays); it
// keeps the larger transmittance of the light pass and the outgoing light
// (texel by texel), so a back-lit phantom, whose visible side is in shadow,
// gets brighter.
TEST(LightVolumeGL, EyeScatteringFollowsTheCameraOnly) {
    Scene scene = lightvolScene(phantom(), 48);
    scene.light.type = LightType::Directional;
    scene.light.direction = -scene.camera.forward();  // from behind the volume
    setParameter(scene, "specular=0");
    const Frame without = renderOk(scene);
    setParameter(scene, "eyeScattering=true");
    const Frame with = renderOk(scene);
    EXPECT_EQ(statOf(with, "lightvolRebuilt"), 0.0);  // the light volume does not depend on it
    EXPECT_EQ(statOf(with, "lightvolEyeRebuilt"), 1.0);
    EXPECT_EQ(statOf(renderOk(scene), "lightvolEyeRebuilt"), 0.0);

    const std::string key = LightVolumeMethod::eyeScatteringKey(scene);
    auto eye = std::dynamic_pointer_cast<IlluminationVolume>(sharedRenderer().cache().lookup(key));
    ASSERT_NE(eye, nullptr);
    const auto incoming = illuminationOf(scene)->readBack();
    const auto combined = eye->readBack();
    ASSERT_EQ(incoming.size(), combined.size());
    int lower = 0;
    for (std::size_t i = 0; i < incoming.size(); ++i)
        lower += combined[i].a < incoming[i].a - 1.5f / 255.0f ? 1 : 0;
    EXPECT_EQ(lower, 0);

    double sumWith = 0.0;
    double sumWithout = 0.0;
    for (std::size_t i = 0; i < with.rgba.size(); ++i) {
        sumWith += with.rgba[i];
        sumWithout += without.rgba[i];
    }
    EXPECT_GT(sumWith, 1.01 * sumWithout) << sumWith << " vs " << sumWithout;  // ~1.9 % measured

    scene.camera = Camera::orbit(60.0f, 10.0f, 2.0f, scene.boundingRadius());
    const Frame moved = renderOk(scene);
    EXPECT_EQ(statOf(moved, "lightvolRebuilt"), 0.0);
    EXPECT_EQ(statOf(moved, "lightvolEyeRebuilt"), 1.0);
}

// The cubic B-spline of a texture at its texel centre (i, j, k): weights
// 1/6, 2/3, 1/6 per axis over the 3^3 neighbours, 1 outside the grid (the
// illumination texture's white border).
glm::vec4 bsplineAtTexel(const std::vector<glm::vec4>& c, glm::ivec3 d, glm::ivec3 at) {
    const float w[3] = {1.0f / 6.0f, 2.0f / 3.0f, 1.0f / 6.0f};
    glm::vec4 sum(0.0f);
    for (int k = -1; k <= 1; ++k)
        for (int j = -1; j <= 1; ++j)
            for (int i = -1; i <= 1; ++i) {
                const glm::ivec3 p = at + glm::ivec3(i, j, k);
                const bool inside = glm::all(glm::greaterThanEqual(p, glm::ivec3(0))) &&
                                    glm::all(glm::lessThan(p, d));
                const glm::vec4 v = inside
                                        ? c[static_cast<std::size_t>((p.z * d.y + p.y) * d.x + p.x)]
                                        : glm::vec4(1.0f);
                sum += w[i + 1] * w[j + 1] * w[k + 1] * v;
            }
    return sum;
}

// lookupFilter interpolating: the illumination texture holds B-spline
// coefficients (RGBA16F, 8 B per cell, and an apron of one cell outside the
// grid) whose cubic B-spline passes through the cells' values at every cell
// centre, those of the trilinear lookup's RGBA16F volume (same inputs). The
// hard shadow of the wall and the floor's at the bottom face are the hard
// cases: the plain B-spline of the values (the "cubic" lookup) misses them
// by more than 10x the tolerance. The tolerance is the 16-bit storage of the
// coefficients over three passes (RGBA8, the default trilinear storage,
// rounds by up to 2e-3). Without the apron the floor's cells at the face
// were off by 0.19.
TEST(LightVolumeGL, InterpolatingCoefficientsPassThroughTheCells) {
    auto volume = shapeVolume(glm::ivec3(32), [](int x, int, int z) {
        return (z >= 2 && z <= 5) || (x >= 8 && x <= 15 && z >= 10 && z <= 15);
    });
    Scene scene = topScene(volume, 0.9f, glm::vec3(0.6f, 0.0f, -0.8f));
    setParameter(scene, "compact=false");
    renderOk(scene);
    const auto samplesVolume = illuminationOf(scene);
    ASSERT_NE(samplesVolume, nullptr);
    const auto samples = samplesVolume->readBack();
    setParameter(scene, "compact=true");
    setParameter(scene, "lookupFilter=interpolating");
    const Frame frame = renderOk(scene);
    EXPECT_EQ(statOf(frame, "lightvolRebuilt"), 1.0);
    const auto coefficientsVolume = illuminationOf(scene);
    ASSERT_NE(coefficientsVolume, nullptr);
    const glm::ivec3 d = coefficientsVolume->dims();
    ASSERT_EQ(d, samplesVolume->dims());
    // RGBA16F although compact, with the apron of coefficients outside the grid.
    ASSERT_EQ(coefficientsVolume->apron(), 1);
    const glm::ivec3 t = coefficientsVolume->textureDims();
    EXPECT_EQ(t, d + 2);
    EXPECT_EQ(coefficientsVolume->memoryBytes(), static_cast<std::size_t>(t.x) * t.y * t.z * 8);
    const auto coefficients = coefficientsVolume->readBack();

    float interpolatedError = 0.0f;
    float smoothedError = 0.0f;
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y)
            for (int x = 0; x < d.x; ++x) {
                const glm::ivec3 at(x, y, z);
                const glm::vec4 s = samples[static_cast<std::size_t>((z * d.y + y) * d.x + x)];
                const glm::vec4 e1 = glm::abs(bsplineAtTexel(coefficients, t, at + 1) - s);
                const glm::vec4 e2 = glm::abs(bsplineAtTexel(samples, d, at) - s);
                interpolatedError = std::max({interpolatedError, e1.r, e1.g, e1.b, e1.a});
                smoothedError = std::max({smoothedError, e2.r, e2.g, e2.b, e2.a});
            }
    EXPECT_LT(interpolatedError, 5e-3f);  // 3.1e-3 on llvmpipe
    EXPECT_GT(smoothedError, 0.05f) << smoothedError;

    // With the eye pass the light pass keeps its samples (the eye pass reads
    // them) and the eye volume, the one looked up, gets the coefficients.
    setParameter(scene, "eyeScattering=true");
    renderOk(scene);
    EXPECT_EQ(illuminationOf(scene)->apron(), 0);
    const std::string eyeKey = LightVolumeMethod::eyeScatteringKey(scene);
    auto eye =
        std::dynamic_pointer_cast<IlluminationVolume>(sharedRenderer().cache().lookup(eyeKey));
    ASSERT_NE(eye, nullptr);
    EXPECT_EQ(eye->apron(), 1);
}

// supersampled: the light is propagated on the grid twice as fine and each
// cell keeps the mean of its 2^3 fine cells, which at resolution 0.5 on a
// 32^3 volume are the cells of resolution 1 (the same grid: 32^3). The
// blocker's shadow edge is where a point sample and a cell mean differ.
TEST(LightVolumeGL, SupersampledCellsAreTheMeansOfTheFineGrid) {
    auto volume = shapeVolume(glm::ivec3(32), [](int x, int, int z) {
        return (z >= 2 && z <= 5) || (x >= 8 && x <= 15 && z >= 10 && z <= 15);
    });
    Scene scene = topScene(volume, 0.9f, glm::vec3(0.6f, 0.0f, -0.8f));
    setParameter(scene, "compact=false");
    setParameter(scene, "resolution=1");
    renderOk(scene);
    const auto fineVolume = illuminationOf(scene);
    ASSERT_NE(fineVolume, nullptr);
    const glm::ivec3 f = fineVolume->dims();
    ASSERT_EQ(f, glm::ivec3(32));
    const auto fine = fineVolume->readBack();
    setParameter(scene, "resolution=0.5");
    renderOk(scene);
    const auto pointSamples = illuminationOf(scene)->readBack();
    setParameter(scene, "supersampled=true");
    const Frame frame = renderOk(scene);
    const auto coarseVolume = illuminationOf(scene);
    ASSERT_EQ(coarseVolume->dims(), glm::ivec3(16));
    EXPECT_GE(statOf(frame, "lightvolBuildBytes"),
              static_cast<double>(fineVolume->buildBytes()));  // the fine grid's temporaries
    const auto coarse = coarseVolume->readBack();

    float meanError = 0.0f;
    float pointError = 0.0f;
    for (int z = 0; z < 16; ++z)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                glm::vec4 mean(0.0f);
                for (int k = 0; k < 8; ++k) {
                    const glm::ivec3 p =
                        2 * glm::ivec3(x, y, z) + glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
                    mean += 0.125f * fine[static_cast<std::size_t>((p.z * f.y + p.y) * f.x + p.x)];
                }
                const std::size_t i = static_cast<std::size_t>((z * 16 + y) * 16 + x);
                meanError = std::max(meanError, std::abs(coarse[i].a - mean.a));
                pointError = std::max(pointError, std::abs(pointSamples[i].a - mean.a));
            }
    EXPECT_LT(meanError, 2e-3f);  // 16-bit storage
    EXPECT_GT(pointError, 0.1f) << pointError;
}

// levelFromImage: a frame at a quarter of the rows (an interactive frame at
// a reduced scale) gets a coarser level than the still, each level is kept,
// and going back to the still's size rebuilds nothing.
TEST(LightVolumeGL, ImageLevelsAreKeptPerLevel) {
    auto volume = shapeVolume(glm::ivec3(32), [](int x, int, int z) {
        return (z >= 2 && z <= 5) || (x >= 8 && x <= 15 && z >= 10 && z <= 15);
    });
    Scene scene = topScene(volume, 0.9f, glm::vec3(0.6f, 0.0f, -0.8f));
    setParameter(scene, "levelFromImage=on");
    scene.viewport = {64, 64};  // 0.5 mm per pixel: level 1, 32^3 cells
    const Frame still = renderOk(scene);
    EXPECT_EQ(statOf(still, "lightvolResolution"), 1.0);
    EXPECT_EQ(illuminationOf(scene)->dims(), glm::ivec3(32));
    scene.viewport = {16, 16};  // 2 mm per pixel: level 1/2
    const Frame interactive = renderOk(scene);
    EXPECT_EQ(statOf(interactive, "lightvolResolution"), 0.5);
    EXPECT_EQ(statOf(interactive, "lightvolRebuilt"), 1.0);
    EXPECT_EQ(illuminationOf(scene)->dims(), glm::ivec3(16));
    scene.viewport = {64, 64};
    EXPECT_EQ(statOf(renderOk(scene), "lightvolRebuilt"), 0.0);
    scene.viewport = {16, 16};
    EXPECT_EQ(statOf(renderOk(scene), "lightvolRebuilt"), 0.0);

    // auto follows the image on a GPU only; on a CPU rasteriser such as
    // this llvmpipe it keeps `resolution` (0.5).
    setParameter(scene, "levelFromImage=auto");
    scene.viewport = {64, 64};
    EXPECT_EQ(statOf(renderOk(scene), "lightvolResolution"),
              currentContextIsSoftwareRasteriser() ? 0.5 : 1.0);
}

// An opaque block filling the far side of the box from the light, seen on
// its face at the box's +x face: the light crossed 12 voxels of it, so that
// face is in shadow. The white border stands for the unattenuated light
// outside only at the faces the light enters through; a lookup at the far
// face used to blend towards it and light the face.
TEST(LightVolumeGL, FacesTheLightLeavesThroughStayInShadow) {
    auto volume = shapeVolume(glm::ivec3(32), [](int x, int, int) { return x >= 20; });
    Scene scene = topScene(volume, 0.9f, glm::vec3(1.0f, 0.0f, 0.0f));
    scene.camera.eye = glm::vec3(100.0f, 0.0f, 0.0f);
    scene.camera.up = glm::vec3(0.0f, 0.0f, 1.0f);
    scene.camera.orthoHeight = 24.0f;  // the face's middle, clear of its edges
    setParameter(scene, "specular=0");
    const Frame far = renderOk(scene);
    double sum = 0.0;
    for (std::size_t i = 0; i < far.rgba.size(); i += 4) sum += far.rgba[i];
    const double meanRed = sum / static_cast<double>(far.rgba.size() / 4);
    EXPECT_LT(meanRed, 10.0) << meanRed;  // 0 now, 21.8 with the lookup blending to the border

    // Seen from the light's side, the face it enters through is lit.
    scene.light.direction = glm::vec3(-1.0f, 0.0f, 0.0f);
    const Frame near = renderOk(scene);
    sum = 0.0;
    for (std::size_t i = 0; i < near.rgba.size(); i += 4) sum += near.rgba[i];
    EXPECT_GT(sum / static_cast<double>(near.rgba.size() / 4), 100.0);  // 124
}

// A client asking for a propagation grid past 2^27 cells (here 260^3 voxels
// at resolution 1, supersampled: 520^3) gets an error before anything is
// allocated, not 1.1 GB of RGBA16F temporaries per face.
TEST(LightVolumeGL, APropagationGridPastTheCapIsRefused) {
    auto volume = shapeVolume(glm::ivec3(260), [](int, int, int z) { return z >= 1; });
    Scene scene = lightvolScene(volume, 16);
    setParameter(scene, "resolution=1");
    setParameter(scene, "supersampled=true");
    auto frame = sharedRenderer().render(scene);
    ASSERT_FALSE(frame);
    EXPECT_NE(frame.message().find("exceeds 2^27"), std::string::npos) << frame.message();
    setParameter(scene, "supersampled=false");  // 260^3: within the cap
    renderOk(scene);
}

// specular = 0 shades without the gradient (the scalar volume is read):
// the same image as a vanishing specular term through the gradient path,
// and the compact RGBA8 illumination matches RGBA16F within 1/255 mean.
TEST(LightVolumeGL, DiffuseOnlyAndCompactMatchTheFullPath) {
    Scene scene = lightvolScene(phantom(), 48);
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::normalize(glm::vec3(0.6f, -0.6f, -0.5f));
    setParameter(scene, "specular=0");
    const Frame diffuse = renderOk(scene);
    EXPECT_EQ(statOf(diffuse, "lightvolGradientFetch"), 0.0);
    setParameter(scene, "specular=0.00001");
    const Frame gradientPath = renderOk(scene);
    EXPECT_EQ(statOf(gradientPath, "lightvolGradientFetch"), 1.0);
    EXPECT_LT(compareFrames(diffuse, gradientPath).meanAbs, 0.5);
    setParameter(scene, "specular=0");
    setParameter(scene, "compact=false");
    EXPECT_LT(compareFrames(diffuse, renderOk(scene)).meanAbs, 1.0);
}

// Top-left directional light on the phantom, default parameters.
TEST(LightVolumeGL, PhantomGolden) {
    Scene scene = lightvolScene(phantom(), 64);
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::normalize(glm::vec3(0.6f, -0.6f, -0.5f));
    EXPECT_EQ(checkGolden("phantom_lightvol", renderOk(scene)), "");
}

// Point light inside the volume (projected onto F0), full resolution.
TEST(LightVolumeGL, PointLightInsideGolden) {
    Scene scene = lightvolScene(phantom(), 64);
    scene.light.type = LightType::Point;
    scene.light.position = glm::vec3(5.0f, 20.0f, 10.0f);
    setParameter(scene, "resolution=1");
    EXPECT_EQ(checkGolden("phantom_lightvol_point", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
