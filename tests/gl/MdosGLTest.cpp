// dos / mdos (solteszova2010, docs/methods/mdos.md): the cone-section
// ellipse against a brute-force intersection, the Eq. 10-11 weights, the
// kernel's orientation, the slice renderer against the ray caster, shadows
// cast away from the light, the tilt clamp, and golden images.
#include <cmath>
#include <functional>
#include <numbers>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/lighting/MdosKernel.h"

namespace obscura {
namespace {

using test::checkGolden;
using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::sharedRenderer;
using test::statOf;

constexpr float PI = std::numbers::pi_v<float>;

// Brute force: apex at height d above the plane z = 0, axis tilted by alpha
// towards +x. A plane point is inside the cone when the angle between it
// and the axis (seen from the apex) is at most theta.
bool insideCone(float d, float theta, float alpha, float x, float y) {
    const glm::vec3 axis(std::sin(alpha), 0.0f, -std::cos(alpha));
    const glm::vec3 toPoint = glm::normalize(glm::vec3(x, y, -d));
    return glm::dot(axis, toPoint) >= std::cos(theta);
}

// Bisection for the boundary from an inside point along a direction.
float boundary(const std::function<bool(float)>& inside, float from, float to) {
    for (int i = 0; i < 60; ++i) {
        const float mid = 0.5f * (from + to);
        (inside(mid) ? from : to) = mid;
    }
    return 0.5f * (from + to);
}

TEST(MdosKernel, UntiltedConeGivesTheHeadlightCircle) {
    const ConeSection s = coneSection(2.0f, PI / 6.0f, 0.0f);
    const float r = 2.0f * std::tan(PI / 6.0f);
    EXPECT_NEAR(s.radius, r, 1e-6f);
    EXPECT_NEAR(s.semiMajor, r, 1e-6f);
    EXPECT_NEAR(s.semiMinor, r, 1e-6f);
    EXPECT_NEAR(s.centreOffset, 0.0f, 1e-6f);
    EXPECT_NEAR(s.axisOffset, 0.0f, 1e-6f);
}

TEST(MdosKernel, TiltedSectionMatchesBruteForce) {
    for (float thetaDeg : {20.0f, 30.0f, 45.0f}) {
        for (float alphaDeg : {10.0f, 30.0f, 40.0f}) {
            if (alphaDeg >= 90.0f - thetaDeg - 1.0f) continue;
            const float d = 1.5f;
            const float theta = glm::radians(thetaDeg);
            const float alpha = glm::radians(alphaDeg);
            const ConeSection s = coneSection(d, theta, alpha);
            const float o = d * std::tan(alpha);
            EXPECT_NEAR(s.axisOffset, o, 1e-5f);
            auto onMajor = [&](float x) { return insideCone(d, theta, alpha, x, 0.0f); };
            const float far = boundary(onMajor, o, o + 100.0f);
            const float near = boundary(onMajor, o, o - 100.0f);
            EXPECT_NEAR(s.farSide, far - o, 1e-4f) << thetaDeg << " " << alphaDeg;
            EXPECT_NEAR(s.nearSide, o - near, 1e-4f) << thetaDeg << " " << alphaDeg;
            EXPECT_NEAR(s.semiMajor, 0.5f * (far - near), 1e-4f);
            const float centre = 0.5f * (far + near);
            EXPECT_NEAR(s.centreOffset, centre - o, 1e-4f);
            auto onMinor = [&](float y) { return insideCone(d, theta, alpha, centre, y); };
            EXPECT_NEAR(s.semiMinor, boundary(onMinor, 0.0f, 100.0f), 1e-4f)
                << thetaDeg << " " << alphaDeg;
            // Eq. 2-4 in the paper's law-of-sines form.
            EXPECT_NEAR(s.radius, d * std::tan(theta) / std::cos(alpha), 1e-5f);
            EXPECT_NEAR(s.farSide, s.radius * std::cos(theta) / std::cos(alpha + theta), 1e-4f);
            EXPECT_NEAR(s.nearSide, s.radius * std::cos(theta) / std::cos(alpha - theta), 1e-4f);
        }
    }
}

TEST(MdosKernel, WeightsFallFromTheAxisPointToTheBorder) {
    const ConeSection s = coneSection(1.0f, glm::radians(30.0f), glm::radians(30.0f));
    for (KernelFalloff f : {KernelFalloff::Linear, KernelFalloff::Gaussian}) {
        EXPECT_NEAR(kernelWeight(s, 0.0f, 0.0f, f), 1.0f, 1e-6f);         // O
        EXPECT_LT(kernelWeight(s, s.farSide * 1.01f, 0.0f, f), 1e-6f);    // beyond A1
        EXPECT_LT(kernelWeight(s, -s.nearSide * 1.01f, 0.0f, f), 1e-6f);  // beyond A2
        EXPECT_LT(kernelWeight(s, s.centreOffset, s.semiMinor * 1.01f, f), 1e-6f);
        EXPECT_GT(kernelWeight(s, s.centreOffset, 0.5f * s.semiMinor, f), 0.0f);
    }
    // Linear: W = 1 - k, so half way from O to A1 (k = 1/2 on the family of
    // ellipses scaled about O) has W = 1/2.
    EXPECT_NEAR(kernelWeight(s, 0.5f * s.farSide, 0.0f, KernelFalloff::Linear), 0.5f, 1e-5f);
    EXPECT_NEAR(kernelWeight(s, s.farSide * 0.999f, 0.0f, KernelFalloff::Linear), 0.0f, 2e-3f);
}

TEST(MdosKernel, KernelIsNormalisedAndPointsToTheLight) {
    const glm::vec2 light = glm::normalize(glm::vec2(-1.0f, 1.0f));
    const ConeSection tilted = coneSection(1.0f, glm::radians(30.0f), glm::radians(40.0f));
    const auto kernel = buildKernel(tilted, light, 7, KernelFalloff::Gaussian);
    float sum = 0.0f;
    glm::vec2 centroid(0.0f);
    for (const KernelTap& t : kernel) {
        sum += t.weight;
        centroid += t.weight * t.offset;
    }
    EXPECT_NEAR(sum, 1.0f, 1e-5f);
    EXPECT_GT(glm::dot(centroid, light), 0.5f * tilted.axisOffset);  // towards the light
    EXPECT_NEAR(glm::dot(centroid, glm::vec2(light.y, -light.x)), 0.0f, 1e-4f);  // symmetric
    // Headlight: centred on the pixel.
    const auto circle =
        buildKernel(coneSection(1.0f, glm::radians(30.0f), 0.0f), light, 5, KernelFalloff::Linear);
    glm::vec2 c(0.0f);
    for (const KernelTap& t : circle) c += t.weight * t.offset;
    EXPECT_NEAR(glm::length(c), 0.0f, 1e-5f);
}

TEST(MdosKernel, TiltLimitLeavesTheSectionAnEllipse) {
    EXPECT_NEAR(glm::degrees(maxTilt(glm::radians(40.0f))), 49.0f, 1e-3f);
    EXPECT_EQ(maxTilt(glm::radians(89.5f)), 0.0f);
}

std::shared_ptr<const Volume> phantom() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    return volume;
}

std::shared_ptr<const Volume> wallVolume() {
    // A wall (x 8..15, all y, z 10..15) over a floor (z 2..5), 32^3.
    static auto volume = [] {
        Volume v(glm::ivec3(32), ScalarType::UInt8);
        v.modality = "synthetic";
        v.name = "mdos-wall";
        for (int z = 0; z < 32; ++z)
            for (int y = 0; y < 32; ++y)
                for (int x = 0; x < 32; ++x) {
                    const bool inside =
                        (z >= 2 && z <= 5) || (x >= 8 && x <= 15 && z >= 10 && z <= 15);
                    v.setValue(x, y, z, inside ? 255.0 : 0.0);
                }
        v.invalidateCache();
        return std::make_shared<const Volume>(std::move(v));
    }();
    return volume;
}

double meanRgb(const Frame& f) {
    double sum = 0.0;
    for (std::size_t i = 0; i < f.rgba.size(); i += 4)
        sum += f.rgba[i] + f.rgba[i + 1] + f.rgba[i + 2];
    return sum / (3.0 * static_cast<double>(f.rgba.size() / 4));
}

// Plain slicing is the emission-absorption integral too: within 3/255 mean
// of the ray caster without jitter (slice planes vs ray samples differ by
// the sample positions only).
TEST(MdosGL, PlainSlicesMatchTheRayCaster) {
    Scene scene = makeScene(phantom(), "generic", "slices", 64);
    scene.settings.jitter = false;
    const Frame sliced = renderOk(scene);
    EXPECT_GT(statOf(sliced, "slices"), 100.0);
    scene.method = "emission-absorption";
    const Frame cast = renderOk(scene);
    const auto d = compareFrames(sliced, cast);
    EXPECT_LT(d.meanAbs, 3.0) << d.meanAbs;
    EXPECT_GT(test::countForeground(sliced), 1000);
}

// Occlusion only darkens, and mdos with the light at the viewer is dos.
TEST(MdosGL, HeadlightMdosIsDos) {
    Scene scene = makeScene(phantom(), "generic", "dos", 64);
    const Frame dos = renderOk(scene);
    scene.method = "slices";
    const Frame plain = renderOk(scene);
    EXPECT_LT(meanRgb(dos), 0.95 * meanRgb(plain));
    scene.method = "mdos";
    scene.light.type = LightType::Headlight;
    const Frame mdos = renderOk(scene);
    EXPECT_EQ(compareFrames(dos, mdos).maxAbs, 0);
    EXPECT_EQ(statOf(mdos, "mdosTiltDegrees"), 0.0);
}

// Seen from above with the light tilted to one side, the floor next to the
// wall is darker on the side away from the light than when the light comes
// from the other side.
TEST(MdosGL, ShadowFallsAwayFromTheLight) {
    auto frameWith = [&](float lightX) {
        Scene scene = makeScene(wallVolume(), "generic", "mdos", 48);
        scene.transferFunction =
            *TransferFunction::fromPoints({{0.0, glm::vec4(1.0f, 1.0f, 1.0f, 0.0f)},
                                           {0.4999, glm::vec4(1.0f, 1.0f, 1.0f, 0.0f)},
                                           {0.5001, glm::vec4(1.0f, 1.0f, 1.0f, 0.9f)},
                                           {1.0, glm::vec4(1.0f, 1.0f, 1.0f, 0.9f)}});
        scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
        scene.camera.target = glm::vec3(0.0f);
        scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
        scene.camera.projection = Projection::Orthographic;
        scene.camera.orthoHeight = 32.0f;
        scene.light.type = LightType::Directional;
        scene.light.direction = glm::vec3(lightX, 0.0f, -0.8f);
        return renderOk(scene);
    };
    // Mean red over pixel columns covering voxel columns [x0, x1].
    auto columns = [](const Frame& f, int x0, int x1) {
        return test::meanRedOverColumns(f, x0, x1, 32.0, 4);
    };
    const Frame fromLeft = frameWith(0.6f);    // light travels +x: shadow right of the wall
    const Frame fromRight = frameWith(-0.6f);  // shadow left of the wall
    const double rightOfWallLitFromLeft = columns(fromLeft, 16, 19);
    const double rightOfWallLitFromRight = columns(fromRight, 16, 19);
    const double leftOfWallLitFromLeft = columns(fromLeft, 4, 7);
    const double leftOfWallLitFromRight = columns(fromRight, 4, 7);
    EXPECT_LT(rightOfWallLitFromLeft, 0.9 * rightOfWallLitFromRight)
        << rightOfWallLitFromLeft << " vs " << rightOfWallLitFromRight;
    EXPECT_LT(leftOfWallLitFromRight, 0.9 * leftOfWallLitFromLeft)
        << leftOfWallLitFromRight << " vs " << leftOfWallLitFromLeft;
}

// The light crosses d / cos(tilt) of medium between two slices. A slab
// (z 7..10) over a floor (z 1..3), opacity tau per voxel, seen from above:
// with extinction s = -ln(1 - tau), the single-scattering radiance along a
// vertical ray is sum over the two layers of (1 - e^(-s h k)) / k, the
// lower one times the slab's e^(-s h_slab k), with k = 1 + 1 / cos(tilt).
// The ratio tilt 60 / tilt 0 is 0.69; without the correction it was 1.
TEST(MdosGL, OcclusionFollowsTheTiltedLightPath) {
    auto volume = test::shapeVolume(glm::ivec3(48, 48, 16), [](int, int, int z) {
        return (z >= 1 && z <= 3) || (z >= 7 && z <= 10);
    });
    const float tau = 0.2f;
    auto frameWith = [&](float tiltDegrees) {
        Scene scene = makeScene(volume, "generic", "mdos", 48);
        scene.transferFunction = test::stepTf(tau);
        scene.camera.eye = glm::vec3(0.0f, 0.0f, 100.0f);
        scene.camera.target = glm::vec3(0.0f);
        scene.camera.up = glm::vec3(0.0f, 1.0f, 0.0f);
        scene.camera.projection = Projection::Orthographic;
        scene.camera.orthoHeight = 48.0f;
        scene.settings.jitter = false;
        scene.light.type = LightType::Directional;
        const float a = glm::radians(tiltDegrees);
        scene.light.direction = glm::vec3(std::sin(a), 0.0f, -std::cos(a));  // travels +x
        const Frame frame = renderOk(scene);
        EXPECT_NEAR(statOf(frame, "mdosTiltDegrees"), tiltDegrees, 0.1);
        return frame;
    };
    const double s = -std::log(1.0 - tau);
    auto radiance = [&](double tiltDegrees) {
        const double k = 1.0 + 1.0 / std::cos(glm::radians(tiltDegrees));
        const double slab = std::exp(-s * 4.0 * k);
        return (1.0 - slab) / k + slab * (1.0 - std::exp(-s * 3.0 * k)) / k;
    };
    // Columns whose light path back to the slab top stays inside the volume.
    const double head = test::meanRedOverColumns(frameWith(0.0f), 20, 40, 48.0, 4);
    const double tilted = test::meanRedOverColumns(frameWith(60.0f), 20, 40, 48.0, 4);
    ASSERT_GT(head, 20.0);
    const double expected = radiance(60.0) / radiance(0.0);
    EXPECT_NEAR(tilted / head, expected, 0.06) << tilted << " / " << head;
}

// Merging taps where the kernel spans few pixels (tapSpacing, here 2
// voxels per pixel): fewer fetches, the image within 1/255 mean of the full
// 3 x 3 kernel; and the merge keeps the weight sum and the centroid.
TEST(MdosGL, MergedTapsMatchTheFullKernel) {
    const glm::vec2 light = glm::normalize(glm::vec2(1.0f, 2.0f));
    const auto kernel = buildKernel(coneSection(1.0f, glm::radians(20.0f), glm::radians(50.0f)),
                                    light, 7, KernelFalloff::Gaussian);
    auto centroid = [](const std::vector<KernelTap>& k) {
        glm::vec3 sum(0.0f);
        for (const KernelTap& t : k) sum += glm::vec3(t.weight * t.offset, t.weight);
        return sum;
    };
    for (auto [bm, bn] : {std::pair{1, 1}, std::pair{3, 1}, std::pair{2, 5}}) {
        const auto reduced = reduceKernel(kernel, light, bm, bn);
        EXPECT_LE(static_cast<int>(reduced.size()), bm * bn);
        const glm::vec3 a = centroid(kernel);
        const glm::vec3 b = centroid(reduced);
        EXPECT_NEAR(b.z, 1.0f, 1e-5f);
        EXPECT_NEAR(glm::length(glm::vec2(a) - glm::vec2(b)), 0.0f, 1e-5f);
    }

    Scene scene = makeScene(phantom(), "generic", "mdos", 32);
    scene.light.type = LightType::Directional;
    const float a = glm::radians(40.0f);  // from the view axis
    scene.light.direction =
        -(std::cos(a) * -scene.camera.forward() + std::sin(a) * scene.camera.up);
    const Frame merged = renderOk(scene);
    EXPECT_LT(statOf(merged, "mdosMeanTaps"), 9.0);
    test::setParameter(scene, "tapSpacing=0");
    const Frame full = renderOk(scene);
    EXPECT_EQ(statOf(full, "mdosMeanTaps"), 9.0);
    EXPECT_LT(compareFrames(merged, full).meanAbs, 1.0);
}

// A light beyond the aperture limit is clamped to it and the frame says so;
// the kernel is rebuilt only when the light moves.
TEST(MdosGL, TiltIsClampedAtTheApertureLimit) {
    Scene scene = makeScene(phantom(), "generic", "mdos", 32);
    const RenderMethod* method = sharedRenderer().findMethod("mdos");
    ASSERT_NE(method, nullptr);
    ASSERT_TRUE(scene.parameters.setFromString(method->parameters(), "aperture=40"));
    scene.light.type = LightType::Directional;
    // 80 degrees off the view direction; aperture 40 allows 49.
    const glm::vec3 back = -scene.camera.forward();
    const glm::vec3 side = scene.camera.right();
    const float a = glm::radians(80.0f);
    scene.light.direction = -(std::cos(a) * back + std::sin(a) * side);
    const Frame clamped = renderOk(scene);
    EXPECT_EQ(statOf(clamped, "mdosTiltClamped"), 1.0);
    EXPECT_NEAR(statOf(clamped, "mdosTiltDegrees"), 49.0, 1e-3);
    EXPECT_NEAR(statOf(clamped, "mdosRequestedTiltDegrees"), 80.0, 0.1);
    EXPECT_GT(test::countForeground(clamped), 100);

    const Frame again = renderOk(scene);
    EXPECT_EQ(statOf(again, "mdosKernelRebuilt"), 0.0);
    // Behind the viewer's hemisphere (120 degrees): clamped the same way.
    const float behind = glm::radians(120.0f);
    scene.light.direction = -(std::cos(behind) * back + std::sin(behind) * side);
    const Frame fromBehind = renderOk(scene);
    EXPECT_EQ(statOf(fromBehind, "mdosTiltClamped"), 1.0);
    EXPECT_NEAR(statOf(fromBehind, "mdosTiltDegrees"), 49.0, 1e-3);
    EXPECT_NEAR(statOf(fromBehind, "mdosRequestedTiltDegrees"), 120.0, 0.1);
    EXPECT_GT(test::countForeground(fromBehind), 100);
    const float b = glm::radians(30.0f);
    scene.light.direction = -(std::cos(b) * back + std::sin(b) * side);
    const Frame inside = renderOk(scene);
    EXPECT_EQ(statOf(inside, "mdosKernelRebuilt"), 1.0);
    EXPECT_EQ(statOf(inside, "mdosTiltClamped"), 0.0);
    EXPECT_NEAR(statOf(inside, "mdosTiltDegrees"), 30.0, 0.1);
}

TEST(MdosGL, PhantomGoldens) {
    Scene scene = makeScene(phantom(), "generic", "dos", 64);
    EXPECT_EQ(checkGolden("phantom_dos", renderOk(scene)), "");
    scene.method = "mdos";
    scene.light.type = LightType::Directional;
    scene.light.direction = glm::normalize(glm::vec3(0.6f, -0.6f, -0.5f));
    EXPECT_EQ(checkGolden("phantom_mdos", renderOk(scene)), "");
}

}  // namespace
}  // namespace obscura
