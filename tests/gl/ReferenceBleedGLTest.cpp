// reference-bleed (docs/methods/reference-bleed.md): the gathered
// environment terms against closed forms (a uniform medium, an opaque
// half-space), colour bleeding from a red wall and its removal by the TF,
// lhist's unclustered limit (histogram weighting) approached by lhist as nc
// grows, lhist's shading reused unchanged, and bad parameters.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/TransferFunctionTexture.h"
#include "render/lhist/LhistPreprocess.h"
#include "render/lhist/LhistTable.h"
#include "render/lhist/LocalHistograms.h"
#include "render/reference/BleedEnvironment.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::volumeFrom;

std::vector<glm::vec4> voxelStepTable(const TransferFunction& tf) {
    return tf.bake(TF_TABLE_SIZE, 1.0);
}

BleedEnvironment gather(const Volume& volume, const TransferFunction& tf,
                        BleedEnvironmentParameters parameters) {
    auto result = computeBleedEnvironment(volume, voxelStepTable(tf), parameters);
    EXPECT_TRUE(result) << result.message();
    return result ? *result : BleedEnvironment{};
}

// One voxel's entries (the closed-form tests need no whole volume).
BleedEntries gatherAt(const Volume& volume, const TransferFunction& tf,
                      const BleedEnvironmentParameters& parameters, glm::ivec3 voxel) {
    auto gatherer = BleedGatherer::create(volume, voxelStepTable(tf), parameters);
    EXPECT_TRUE(gatherer) << gatherer.message();
    return gatherer ? (*gatherer)->entries(voxel.x, voxel.y, voxel.z) : BleedEntries{};
}

std::size_t indexOf(const Volume& volume, int x, int y, int z) {
    return (static_cast<std::size_t>(z) * volume.dims.y + y) * volume.dims.x + x;
}

// A uniform medium of one-voxel opacity alpha: along a ray the environment
// starts where the ray leaves the centre voxel's cube, l(w) = 0.5 / max|w_i|,
// so O = mean over the hemisphere of 1 - (1 - alpha)^(r - l(w)); the
// histogram weighting gives alpha itself. E = colour * O in both.
TEST(ReferenceBleedGLTest, UniformMediumMatchesTheClosedForms) {
    // 20^3 of 200, one corner voxel 0 (so f = 1 in the medium), far from
    // the r = 4 sphere about (10, 10, 10).
    auto volume =
        volumeFrom({20, 20, 20}, [](int x, int y, int z) { return x + y + z == 0 ? 0.0 : 200.0; });
    const float alpha = 0.3f;
    const glm::vec3 colour(0.8f, 0.3f, 0.1f);
    const TransferFunction tf = test::stepTf(alpha, colour);
    const int r = 4;
    const glm::ivec3 centre(10, 10, 10);

    BleedEnvironmentParameters rays;
    rays.radius = r;
    rays.directions = 512;
    rays.stepVoxels = 0.02f;
    const BleedEntries transmitted = gatherAt(*volume, tf, rays, centre);
    // f is flat: the split axis is +z (LocalHistograms' choice).
    double forward = 0.0, backward = 0.0;
    int forwardCount = 0, backwardCount = 0;
    for (const glm::vec3& w : fibonacciSphere(rays.directions)) {
        const double inside = 0.5 / std::max({std::abs(w.x), std::abs(w.y), std::abs(w.z)});
        const double o = 1.0 - std::pow(1.0 - alpha, r - inside);
        (w.z > 0.0f ? forward : backward) += o;
        ++(w.z > 0.0f ? forwardCount : backwardCount);
    }
    forward /= forwardCount;
    backward /= backwardCount;
    const glm::vec4 f = transmitted.forward;
    const glm::vec4 b = transmitted.backward;
    std::printf("uniform medium: O forward %.4f (closed form %.4f), backward %.4f (%.4f)\n", f.a,
                forward, b.a, backward);
    EXPECT_NEAR(f.a, forward, 0.005);
    EXPECT_NEAR(b.a, backward, 0.005);
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(f[c], colour[c] * f.a, 1e-4);
        EXPECT_NEAR(b[c], colour[c] * b.a, 1e-4);
    }

    BleedEnvironmentParameters histogram;
    histogram.weighting = BleedWeighting::Histogram;
    histogram.radius = r;
    const BleedEntries summed = gatherAt(*volume, tf, histogram, centre);
    for (const glm::vec4& e : {summed.forward, summed.backward}) {
        EXPECT_NEAR(e.a, alpha, 1e-4);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], colour[c] * alpha, 1e-4);
    }
}

// An opaque white half-space z <= 9 seen from the empty voxel (12, 12, 13),
// d = 3.5 above its face: every downward ray steeper than cos = d / r
// reaches it and is stopped, so O_backward = 1 - d / r (uniform in cos
// over the hemisphere), O_forward = 0, E = O (white). The histogram counts
// the same voxels by 1/d^2: O = sum_{dz <= -4} w / (sum w / 2), less.
TEST(ReferenceBleedGLTest, OpaqueHalfSpaceOccludesTheConeThatReachesIt) {
    auto volume = volumeFrom({24, 24, 24}, [](int, int, int z) { return z <= 9 ? 200.0 : 0.0; });
    const TransferFunction tf = test::stepTf(1.0f);
    const int r = 6;
    const glm::ivec3 at(12, 12, 13);

    BleedEnvironmentParameters rays;
    rays.radius = r;
    rays.directions = 2048;
    rays.stepVoxels = 0.05f;
    const BleedEntries transmitted = gatherAt(*volume, tf, rays, at);
    const glm::vec4 open = transmitted.forward;
    const glm::vec4 toward = transmitted.backward;
    const double expected = 1.0 - 3.5 / r;
    std::printf("half-space: O backward %.4f (closed form %.4f), forward %.4f\n", toward.a,
                expected, open.a);
    EXPECT_NEAR(toward.a, expected, 0.01);
    EXPECT_EQ(open.a, 0.0f);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(toward[c], toward.a, 1e-5);

    BleedEnvironmentParameters histogram;
    histogram.weighting = BleedWeighting::Histogram;
    histogram.radius = r;
    const BleedEntries summed = gatherAt(*volume, tf, histogram, at);
    double below = 0.0, total = 0.0;
    for (const SphereOffset& o : sphereOffsets(r, volume->spacing)) {
        total += o.weight;
        if (o.step.z <= -4) below += o.weight;
    }
    std::printf("half-space: histogram O backward %.4f (sum %.4f)\n", summed.backward.a,
                below / (0.5 * total));
    EXPECT_NEAR(summed.backward.a, below / (0.5 * total), 1e-4);
    EXPECT_EQ(summed.forward.a, 0.0f);
    EXPECT_LT(summed.backward.a, toward.a - 0.1);  // a wall at d counts (r - d) / r

    // The face layer's voxel (12, 12, 9): its open hemisphere (+z) runs
    // along the layer, and a ray leaving the centre cube through a side face
    // (w_z < max(|w_x|, |w_y|)) enters an opaque neighbour of that layer.
    // openOffset 1 starts the open side one voxel out: nothing there.
    const glm::ivec3 face(12, 12, 9);
    double sideways = 0.0;
    int upward = 0;
    for (const glm::vec3& w : fibonacciSphere(rays.directions)) {
        if (w.z <= 0.0f) continue;
        ++upward;
        if (w.z < std::max(std::abs(w.x), std::abs(w.y))) sideways += 1.0;
    }
    const BleedEntries layer = gatherAt(*volume, tf, rays, face);
    std::printf("face layer: O open %.4f (closed form %.4f)\n", layer.backward.a,
                sideways / upward);
    EXPECT_NEAR(layer.backward.a, sideways / upward, 0.02);
    EXPECT_NEAR(layer.forward.a, 1.0, 1e-4);  // into the slab
    BleedEnvironmentParameters offset = rays;
    offset.openOffset = 1.0f;
    EXPECT_EQ(gatherAt(*volume, tf, offset, face).backward.a, 0.0f);
}

// A white floor (z <= 3, value 200) and a red wall (x <= 3 above it, 100):
// the open hemisphere of the empty voxel just above the floor next to the
// wall sees red, one far from the wall sees nothing; a TF without the red
// band takes the red out of the environment entirely.
TEST(ReferenceBleedGLTest, RedWallBleedsOntoTheWhiteFloorUntilTheTfRemovesIt) {
    auto volume = volumeFrom({24, 24, 24}, [](int x, int, int z) {
        if (z <= 3) return 200.0;
        return x <= 3 ? 100.0 : 0.0;
    });
    auto band = [](double centre, glm::vec3 rgb) {
        return std::vector<TfPoint>{{centre - 0.06, glm::vec4(rgb, 0.0f)},
                                    {centre - 0.04, glm::vec4(rgb, 1.0f)},
                                    {centre + 0.04, glm::vec4(rgb, 1.0f)},
                                    {centre + 0.06, glm::vec4(rgb, 0.0f)}};
    };
    auto tfOf = [&](bool red) {
        std::vector<TfPoint> points = {{0.0, glm::vec4(0.0f)}};
        if (red)
            for (const TfPoint& p : band(0.5, {0.9f, 0.1f, 0.1f})) points.push_back(p);
        // The floor is the brightest value, f = 1.
        points.push_back({0.9, glm::vec4(glm::vec3(0.9f), 0.0f)});
        points.push_back({0.92, glm::vec4(glm::vec3(0.9f), 1.0f)});
        points.push_back({1.0, glm::vec4(glm::vec3(0.9f), 1.0f)});
        auto tf = TransferFunction::fromPoints(points);
        EXPECT_TRUE(tf) << tf.message();
        return *tf;
    };
    const std::size_t nearWall = indexOf(*volume, 5, 12, 4);
    const std::size_t farFromWall = indexOf(*volume, 18, 12, 4);
    for (BleedWeighting weighting : {BleedWeighting::Transmittance, BleedWeighting::Histogram}) {
        BleedEnvironmentParameters p;
        p.weighting = weighting;
        p.radius = 4;
        p.directions = 256;
        const BleedEnvironment red = gather(*volume, tfOf(true), p);
        // Above the floor the gradient points down into it: backward = up.
        const glm::vec4 e = red.backward[nearWall];
        std::printf("weighting %d: open side next to the wall E (%.3f %.3f %.3f) O %.3f\n",
                    static_cast<int>(weighting), e.r, e.g, e.b, e.a);
        EXPECT_GT(e.a, 0.1);
        EXPECT_GT(e.r, 4.0f * e.g);  // its mean colour is the wall's red
        EXPECT_EQ(red.backward[farFromWall].a, 0.0f);
        EXPECT_NEAR(red.forward[farFromWall].r, red.forward[farFromWall].g, 1e-6);  // white floor

        const BleedEnvironment white = gather(*volume, tfOf(false), p);
        EXPECT_EQ(white.backward[nearWall], glm::vec4(0.0f));
        const glm::vec4 floor = white.forward[nearWall];
        EXPECT_GT(floor.a, 0.1);
        EXPECT_NEAR(floor.r, floor.g, 1e-6);
    }
}

// lhist's table entries per voxel approach the histogram weighting's sums
// as nc grows: the difference is the clustering alone.
TEST(ReferenceBleedGLTest, LhistApproachesTheUnclusteredSumsAsClustersGrow) {
    const Volume volume = makeCornellBox(32);
    Scene scene = makeScene(std::make_shared<const Volume>(volume), "cornell", "phong", 32);
    const std::vector<glm::vec4> tf = voxelStepTable(scene.transferFunction);
    BleedEnvironmentParameters p;
    p.weighting = BleedWeighting::Histogram;
    p.radius = 3;
    const BleedEnvironment exact = gather(volume, scene.transferFunction, p);
    auto meanError = [&](int clusters) {
        LhistParameters parameters;
        parameters.radius = 3;
        parameters.clusters = clusters;
        auto h = computeClusteredHistograms(volume, parameters, {}, nullptr);
        EXPECT_TRUE(h) << h.message();
        if (!h) return 1.0;
        const auto table =
            computeEnvironmentTable(**h, tf, fullHemisphereMass(3, volume.spacing), {});
        double sum = 0.0;
        for (std::size_t i = 0; i < exact.forward.size(); ++i) {
            const glm::vec4 df = table[(*h)->forwardIds[i]] - exact.forward[i];
            const glm::vec4 db = table[(*h)->backwardIds[i]] - exact.backward[i];
            sum += std::abs(df.a) + std::abs(db.a) + std::abs(df.r) + std::abs(db.r);
        }
        return sum / (4.0 * static_cast<double>(exact.forward.size()));
    };
    const double coarse = meanError(8);
    const double fine = meanError(1024);
    std::printf("mean |lhist - unclustered| per voxel (O and E.r): nc 8 %.5f, nc 1024 %.5f\n",
                coarse, fine);
    EXPECT_LT(fine, 0.25 * coarse);
    EXPECT_LT(fine, 0.004);
}

Scene cornellScene(const std::string& method) {
    static const auto volume = std::make_shared<const Volume>(makeCornellBox(32));
    Scene scene = makeScene(volume, "cornell", method, 64);
    setParameter(scene, "radius=3");
    return scene;
}

// The same shading code: with the environment switched off (occlusion 0,
// bleeding 0) reference-bleed draws lhist's image exactly; with it on, the
// histogram weighting draws what lhist at nc 1024 draws, within the
// clustering error, and far closer than lhist at nc 8.
TEST(ReferenceBleedGLTest, ShadesWithLhistsFormula) {
    Scene reference = cornellScene("reference-bleed");
    setParameter(reference, "weighting=histogram");
    auto lhist = [&](int clusters, bool environment) {
        Scene scene = cornellScene("lhist");
        setParameter(scene, "clusters=" + std::to_string(clusters));
        if (!environment) {
            setParameter(scene, "occlusion=0");
            setParameter(scene, "bleeding=0");
        }
        return renderOk(scene);
    };
    Scene off = reference;
    setParameter(off, "occlusion=0");
    setParameter(off, "bleeding=0");
    EXPECT_LT(compareFrames(renderOk(off), lhist(8, false)).meanAbs, 0.01);

    const Frame truth = renderOk(reference);
    test::writePng("reference_bleed_cornell.png", truth);
    const double fine = compareFrames(truth, lhist(1024, true)).meanAbs;
    const double coarse = compareFrames(truth, lhist(8, true)).meanAbs;
    const double none = compareFrames(truth, lhist(8, false)).meanAbs;
    std::printf(
        "mean |diff| to the unclustered image: lhist nc 1024 %.3f, nc 8 %.3f, no "
        "environment %.3f\n",
        fine, coarse, none);
    EXPECT_LT(fine, 1.0);
    EXPECT_LT(fine, 0.5 * coarse);
    EXPECT_GT(none, 2.0);  // the environment terms are visible in the image

    // Transmittance sees at least what the histogram sees along every ray
    // (1 - prod(1 - a_i) >= any a_i >= their weighted mean): darker.
    Scene rays = cornellScene("reference-bleed");
    const Frame transmitted = renderOk(rays);
    ASSERT_NE(transmitted.stats.find("referenceBleedMs"), transmitted.stats.end());
    auto meanRgb = [](const Frame& frame) {
        double sum = 0.0;
        for (std::size_t i = 0; i < frame.rgba.size(); i += 4)
            sum += frame.rgba[i] + frame.rgba[i + 1] + frame.rgba[i + 2];
        return sum / (3.0 * static_cast<double>(frame.rgba.size() / 4));
    };
    std::printf("mean RGB: transmittance %.2f, histogram %.2f; environment %.0f ms\n",
                meanRgb(transmitted), meanRgb(truth), transmitted.stats.at("referenceBleedMs"));
    EXPECT_LT(meanRgb(transmitted), meanRgb(truth) - 1.0);
}

TEST(ReferenceBleedGLTest, BadParametersFailCleanly) {
    Scene scene = cornellScene("reference-bleed");
    const RenderMethod* method = test::sharedRenderer().findMethod("reference-bleed");
    ASSERT_NE(method, nullptr);
    for (const char* bad :
         {"radius=0", "radius=33", "directions=8", "rayStep=0", "glow=2", "weighting=cones"})
        EXPECT_FALSE(scene.parameters.setFromString(method->parameters(), bad)) << bad;
    const Volume volume = makeCornellBox(8);
    BleedEnvironmentParameters p;
    p.directions = 1;
    auto result = computeBleedEnvironment(volume, voxelStepTable(scene.transferFunction), p);
    ASSERT_FALSE(result);
    EXPECT_NE(result.message().find("directions"), std::string::npos) << result.message();

    // More work than the render thread may spend: refused before starting.
    const Volume large = makeCornellBox(64);
    BleedEnvironmentParameters heavy;
    heavy.radius = 32;
    heavy.directions = 4096;
    heavy.stepVoxels = 0.05f;
    EXPECT_GT(bleedGatherWork(large, heavy), MAX_BLEED_GATHER_WORK);
    auto refused = computeBleedEnvironment(large, voxelStepTable(scene.transferFunction), heavy);
    ASSERT_FALSE(refused);
    EXPECT_NE(refused.message().find("limit"), std::string::npos) << refused.message();
}

}  // namespace
}  // namespace obscura
