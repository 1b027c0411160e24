// The reference renderers (docs/methods/evaluation.md) are right, not only
// converged: analytic scenes with closed-form answers (Beer-Lambert slab
// for single scattering, obscurance in a homogeneous half-space), the
// 1/sqrt(N) convergence their standard error claims, and accumulation that
// restarts exactly when the image would change.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/gpu/GlProgram.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/ShaderBindings.h"
#include "render/reference/ExtinctionTable.h"
#include "render/reference/ProgressiveAccumulator.h"
#include "render/reference/ReferencePass.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::setParameter;
using test::sharedRenderer;
using test::stepTf;

// A synthetic volume (index axes = world axes, 1 mm voxels) that is 255
// where `inside(z)` holds, 0 elsewhere.
std::shared_ptr<const Volume> layeredVolume(glm::ivec3 dims,
                                            const std::function<bool(int)>& inside) {
    Volume v(dims, ScalarType::UInt8);
    v.modality = "synthetic";
    v.name = "layer";
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) v.setValue(x, y, z, inside(z) ? 255.0 : 0.0);
    v.invalidateCache();
    return std::make_shared<const Volume>(std::move(v));
}

// Orthographic camera on +z looking down -z, showing `height` mm.
Camera topCamera(float height) {
    Camera c;
    c.eye = glm::vec3(0.0f, 0.0f, 100.0f);
    c.target = glm::vec3(0.0f);
    c.up = glm::vec3(0.0f, 1.0f, 0.0f);
    c.projection = Projection::Orthographic;
    c.orthoHeight = height;
    return c;
}

Scene analyticScene(std::shared_ptr<const Volume> volume, const std::string& method, float tau,
                    int size) {
    Scene scene = makeScene(std::move(volume), "generic", method, size);
    scene.transferFunction = stepTf(tau);
    scene.camera = topCamera(16.0f);
    scene.settings.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    return scene;
}

Frame renderFrames(const Scene& scene, int frames) {
    Frame last;
    for (int i = 0; i < frames; ++i) {
        auto frame = sharedRenderer().render(scene);
        EXPECT_TRUE(frame) << frame.message();
        if (!frame) return {};
        last = std::move(*frame);
    }
    return last;
}

// The key the renderer keeps `scene`'s accumulation under.
std::string accumulationKey(const Scene& scene) {
    auto parameters = sharedRenderer().validate(scene);
    EXPECT_TRUE(parameters) << parameters.message();
    Scene completed = scene;
    completed.parameters = *parameters;
    ReferencePassSetup setup;
    setup.method = scene.method;
    setup.dependsOnLight = scene.method == "reference-light";
    return referenceAccumulationKey(completed, setup);
}

// The accumulation the renderer keeps for `scene`, found through the same key.
std::shared_ptr<ProgressiveAccumulator> accumulatorFor(const Scene& scene) {
    return std::dynamic_pointer_cast<ProgressiveAccumulator>(
        sharedRenderer().cache().lookup(accumulationKey(scene)));
}

// Mean of channel c over all pixels.
double meanChannel(const std::vector<glm::vec4>& image, int c) {
    double sum = 0.0;
    for (const glm::vec4& p : image) sum += p[c];
    return sum / static_cast<double>(image.size());
}

double stat(const Frame& frame, const std::string& name) {
    auto it = frame.stats.find(name);
    EXPECT_NE(it, frame.stats.end()) << name;
    return it != frame.stats.end() ? it->second : -1.0;
}

// --- Closed forms. sigma per mm, lengths in mm (1 mm voxels).

// Mean over the upper hemisphere (mu = cos to the outward normal, uniform
// in solid angle) of exp(-sigma * min(R, h / mu)) for a point h below the
// surface of a half-space: the path leaves the medium after h / mu.
double upperHemisphereTransmittance(double sigma, double radius, double h) {
    const int n = 4000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        const double mu = (i + 0.5) / n;
        sum += std::exp(-sigma * std::min(radius, h / mu));
    }
    return sum / n;
}

// Ambient visibility V(h) over the sphere: the lower half stays in the
// medium for the whole radius.
double sphereVisibility(double sigma, double radius, double h) {
    return 0.5 * std::exp(-sigma * radius) + 0.5 * upperHemisphereTransmittance(sigma, radius, h);
}

// Ambient visibility over the sphere from a point g above the surface of
// the half-space (origin "surface"): the upper half sees empty space, a
// lower ray crosses g / mu of it before the medium.
double sphereVisibilityAbove(double sigma, double radius, double g) {
    const int n = 4000;
    double lower = 0.0;
    for (int i = 0; i < n; ++i) {
        const double mu = (i + 0.5) / n;
        lower += std::exp(-sigma * std::max(0.0, radius - g / mu));
    }
    return 0.5 + 0.5 * lower / n;
}

// E over the primary jitter u of V((k + u) dt): the shaded point is the
// (k+1)-th sample inside the medium, whose first sample lies u dt deep.
double expectedOverJitter(const std::function<double(double)>& visibility, int k, double dt) {
    const int n = 200;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += visibility((k + (i + 0.5) / n) * dt);
    return sum / n;
}

// Samples inside before the accumulated opacity reaches `threshold`.
int samplesBeforeHit(double tau, double stepRatio, double threshold) {
    const double alpha = correctOpacity(tau, stepRatio);
    double a = 0.0;
    int k = 0;
    while (a + (1.0 - a) * alpha < threshold) {
        a += (1.0 - a) * alpha;
        ++k;
    }
    return k;
}

TEST(ReferenceGLTest, BindingsInGlslMatchCpp) {
    for (const char* shader : {"reference_ao.frag", "reference_light.frag"}) {
        auto program =
            GlProgram::build({{GL_VERTEX_SHADER, "fullscreen.vert"}, {GL_FRAGMENT_SHADER, shader}});
        ASSERT_TRUE(program) << program.message();
        GLint unit = -1;
        glGetUniformiv(program->id(), program->uniform("uExtinction"), &unit);
        EXPECT_EQ(unit, BINDING_EXTINCTION) << shader;
        glGetUniformiv(program->id(), program->uniform("uVolume"), &unit);
        EXPECT_EQ(unit, BINDING_VOLUME) << shader;
    }
}

TEST(ReferenceGLTest, ExtinctionTableIsMinusLogTransmittancePerReferenceStep) {
    EXPECT_DOUBLE_EQ(opticalDepthPerReferenceStep(0.0), 0.0);
    EXPECT_NEAR(opticalDepthPerReferenceStep(0.5), std::log(2.0), 1e-12);
    EXPECT_EQ(opticalDepthPerReferenceStep(1.0), OPAQUE_OPTICAL_DEPTH);
    // Consistent with the opacity correction: h reference steps of depth d
    // have opacity 1 - (1 - tau)^h.
    const double tau = 0.3;
    EXPECT_NEAR(1.0 - std::exp(-2.5 * opticalDepthPerReferenceStep(tau)), correctOpacity(tau, 2.5),
                1e-12);
}

// Single scattering in a homogeneous slab of thickness D lit along its
// normal, seen orthographically along the normal. A point s deep has
// camera-side transmittance exp(-sigma s); the light reaches it through
// exp(-sigma s) (light from the camera side) or exp(-sigma (D - s)) (from
// behind), so with L = integral_0^D sigma c E T_cam T_light ds:
//   front: c E (1 - exp(-2 sigma D)) / 2,   back: c E sigma D exp(-sigma D).
TEST(ReferenceGLTest, LightSlabMatchesBeerLambert) {
    const auto slab = layeredVolume({32, 32, 32}, [](int z) { return z >= 8 && z < 24; });
    const float tau = 0.05f;
    const glm::vec3 colour(1.0f, 0.5f, 0.25f);
    const double sigma = -std::log(1.0 - tau);  // per mm, dt0 = 1 mm
    const double depth = 16.0;
    struct Case {
        const char* name;
        glm::vec3 lightDirection;
        double expected;
    };
    const Case cases[] = {
        {"front", {0.0f, 0.0f, -1.0f}, (1.0 - std::exp(-2.0 * sigma * depth)) / 2.0},
        {"back", {0.0f, 0.0f, 1.0f}, sigma * depth * std::exp(-sigma * depth)},
    };
    for (const Case& c : cases) {
        Scene scene = analyticScene(slab, "reference-light", tau, 32);
        scene.transferFunction = stepTf(tau, colour);
        scene.light.type = LightType::Directional;
        scene.light.direction = c.lightDirection;
        setParameter(scene, "samplesPerFrame=16");
        const Frame frame = renderFrames(scene, 8);
        EXPECT_EQ(stat(frame, "samples"), 128.0);
        auto accumulator = accumulatorFor(scene);
        ASSERT_TRUE(accumulator);
        const std::vector<glm::vec4> image = accumulator->readMean();
        for (int ch = 0; ch < 3; ++ch) {
            const double expected = c.expected * colour[ch];
            const double measured = meanChannel(image, ch);
            std::printf("[slab %s] channel %d: reference %.5f analytic %.5f (%.3f%%)\n", c.name, ch,
                        measured, expected, 100.0 * (measured / expected - 1.0));
            EXPECT_NEAR(measured, expected, 0.01 * expected) << c.name << " channel " << ch;
        }
        // The 8-bit frame shows the same value.
        const std::size_t centre = (16 * 32 + 16) * 4;
        EXPECT_NEAR(frame.rgba[centre], 255.0 * c.expected, 2.0) << c.name;
    }
}

// Obscurance in a half-space z < 0 (world) of extinction sigma, radius R,
// seen from above: the shaded point lies h = (k + u) dt deep, and
//   sphere:      V(h) = exp(-sigma R) / 2 + (1/2) int_0^1 exp(-sigma min(R, h/mu)) dmu,
//   hemisphere:  V(h) = int_0^1 exp(-sigma min(R, h/mu)) dmu (normal +z),
// averaged over the jitter u. With origin "surface" the rays start at the
// last empty sample, g = (1 - u) dt above the surface: V = 1 over the
// hemisphere, and over the sphere
//   V(g) = 1/2 + (1/2) int_0^1 exp(-sigma max(0, R - g/mu)) dmu. The volume is 64x64x32 voxels (1
//   mm), the
// medium 16 deep and the pixels within 8 mm of the axis, so every AO ray of
// R = 8 sees the half-space only.
TEST(ReferenceGLTest, AoHalfSpaceMatchesClosedForm) {
    const auto halfSpace = layeredVolume({64, 64, 32}, [](int z) { return z < 16; });
    const float tau = 0.1f;
    const double sigma = -std::log(1.0 - tau);
    const double radius = 8.0;
    const double dt = 0.5;  // settings.stepVoxels
    struct Case {
        const char* name;
        const char* domain;
        double threshold;
        bool hemisphere;
        bool fromSurface;
    };
    const Case cases[] = {
        {"surface, sphere", "sphere", 0.01, false, false},
        {"surface, hemisphere", "hemisphere", 0.01, true, false},
        {"inside, sphere", "sphere", 0.5, false, false},
        {"inside, origin surface, sphere", "sphere", 0.5, false, true},
        {"inside, origin surface, hemisphere", "hemisphere", 0.5, true, true},
    };
    for (const Case& c : cases) {
        const int k = samplesBeforeHit(tau, dt, c.threshold);
        const double expected =
            c.fromSurface
                ? (c.hemisphere
                       ? 1.0
                       : expectedOverJitter(
                             [&](double g) { return sphereVisibilityAbove(sigma, radius, dt - g); },
                             0, dt))
                : expectedOverJitter(
                      [&](double h) {
                          return c.hemisphere ? upperHemisphereTransmittance(sigma, radius, h)
                                              : sphereVisibility(sigma, radius, h);
                      },
                      k, dt);
        Scene scene = analyticScene(halfSpace, "reference-ao", tau, 32);
        setParameter(scene, std::string("origin=") + (c.fromSurface ? "surface" : "first-hit"));
        setParameter(scene, "output=ao");
        setParameter(scene, "radius=8");
        setParameter(scene, std::string("domain=") + c.domain);
        setParameter(scene, "threshold=" + std::to_string(c.threshold));
        const Frame frame = renderFrames(scene, 16);
        auto accumulator = accumulatorFor(scene);
        ASSERT_TRUE(accumulator);
        const double measured = meanChannel(accumulator->readMean(), 0);
        std::printf(
            "[half-space %s] hit after %d samples inside: reference %.5f analytic %.5f "
            "(%.3f%%), standard error %.5f\n",
            c.name, k, measured, expected, 100.0 * (measured / expected - 1.0),
            stat(frame, "standard_error"));
        EXPECT_NEAR(measured, expected, 0.01 * expected) << c.name;
    }
}

// The error of N batches against a long run shrinks as 1/sqrt(N), and the
// reported standard error says how large it is.
TEST(ReferenceGLTest, ErrorShrinksAsInverseSquareRootOfSamples) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    for (const char* method : {"reference-ao", "reference-light"}) {
        Scene scene = makeScene(phantom, "generic", method, 32);
        scene.light.type = LightType::Directional;
        scene.light.direction = glm::normalize(glm::vec3(0.5f, -1.0f, -0.3f));
        const int n = 4;
        std::vector<glm::vec4> few, more;
        double errorFew = 0.0, errorMore = 0.0;
        for (int batch = 1; batch <= 16 * n; ++batch) {
            const Frame frame = renderFrames(scene, 1);
            if (batch == n || batch == 4 * n) {
                (batch == n ? few : more) = accumulatorFor(scene)->readMean();
                (batch == n ? errorFew : errorMore) = stat(frame, "standard_error");
            }
        }
        const std::vector<glm::vec4> converged = accumulatorFor(scene)->readMean();
        auto rms = [&](const std::vector<glm::vec4>& image) {
            double sum = 0.0;
            for (std::size_t i = 0; i < image.size(); ++i)
                for (int c = 0; c < 3; ++c) {
                    const double d = image[i][c] - converged[i][c];
                    sum += d * d;
                }
            return std::sqrt(sum / (3.0 * static_cast<double>(image.size())));
        };
        const double ratio = rms(few) / rms(more);
        // The long run shares the first batches: expected ratio
        // sqrt((1/N - 1/16N) / (1/4N - 1/16N)) = 2.24.
        std::printf(
            "[%s] rms error vs %d batches: %.5f at %d, %.5f at %d: ratio %.3f; "
            "reported standard error %.5f, %.5f: ratio %.3f\n",
            method, 16 * n, rms(few), n, rms(more), 4 * n, ratio, errorFew, errorMore,
            errorFew / errorMore);
        EXPECT_GT(ratio, 1.5) << method;
        EXPECT_LT(ratio, 2.7) << method;
        EXPECT_GT(errorFew / errorMore, 1.5) << method;
        EXPECT_LT(errorFew / errorMore, 2.7) << method;
        EXPECT_GT(rms(few), 1e-4) << method;  // there is noise to shrink
    }
}

TEST(ReferenceGLTest, AccumulationRestartsOnChangeAndContinuesOtherwise) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(32));
    Scene scene = makeScene(phantom, "generic", "reference-ao", 32);
    setParameter(scene, "samplesPerFrame=8");
    auto samples = [](const Scene& s) { return stat(renderFrames(s, 1), "samples"); };
    EXPECT_EQ(samples(scene), 8.0);
    EXPECT_EQ(samples(scene), 16.0);
    scene.settings.frameIndex += 1;  // the baselines' jitter seed: no change here
    EXPECT_EQ(samples(scene), 24.0);
    scene.light.type = LightType::Directional;  // AO does not depend on the light
    EXPECT_EQ(samples(scene), 32.0);

    Scene moved = scene;
    moved.camera = Camera::orbit(40.0f, 20.0f, 2.6f, moved.boundingRadius());
    EXPECT_EQ(samples(moved), 8.0);
    Scene retf = scene;
    retf.transferFunction = *TransferFunction::load("ct-bone", phantom->valueRange());
    EXPECT_EQ(samples(retf), 8.0);
    Scene reparam = scene;
    setParameter(reparam, "radius=4");
    EXPECT_EQ(samples(reparam), 8.0);
    EXPECT_EQ(samples(scene), 40.0);  // the original is still cached
    Scene resized = scene;
    resized.viewport = {24, 32};
    EXPECT_EQ(samples(resized), 8.0);

    // The sample target stops accumulation; raising it continues.
    setParameter(scene, "samples=48");
    EXPECT_EQ(samples(scene), 48.0);
    const Frame stopped = renderFrames(scene, 1);
    EXPECT_EQ(stat(stopped, "samples"), 48.0);
    EXPECT_EQ(stat(stopped, "converged"), 1.0);
    setParameter(scene, "samples=1000");
    EXPECT_EQ(samples(scene), 56.0);

    // The light keys reference-light.
    Scene lit = makeScene(phantom, "generic", "reference-light", 32);
    setParameter(lit, "samplesPerFrame=2");
    EXPECT_EQ(samples(lit), 2.0);
    EXPECT_EQ(samples(lit), 4.0);
    lit.light.type = LightType::Directional;
    lit.light.direction = glm::vec3(1.0f, 0.0f, 0.0f);
    EXPECT_EQ(samples(lit), 2.0);
}

// A batch split into bands over several frames (bounded frame cost) gives
// exactly the image of one unsplit frame: the seeds depend on pixel and
// batch only.
TEST(ReferenceGLTest, BandsSplitWorkWithoutChangingTheResult) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(32));
    Scene scene = makeScene(phantom, "generic", "reference-ao", 32);
    setParameter(scene, "samplesPerFrame=16");
    setParameter(scene, "stepsPerFrame=131072");  // 32 x 32 x 16 rays x 32 steps: 4 bands
    for (int frame = 0; frame < 3; ++frame) EXPECT_EQ(stat(renderFrames(scene, 1), "samples"), 0.0);
    EXPECT_EQ(stat(renderFrames(scene, 1), "samples"), 16.0);
    const std::vector<glm::vec4> banded = accumulatorFor(scene)->readMean();

    sharedRenderer().cache().erase(accumulationKey(scene));  // start over
    setParameter(scene, "stepsPerFrame=8388608");
    EXPECT_EQ(stat(renderFrames(scene, 1), "samples"), 16.0);
    const std::vector<glm::vec4> whole = accumulatorFor(scene)->readMean();
    ASSERT_EQ(banded.size(), whole.size());
    int differing = 0;
    for (std::size_t i = 0; i < whole.size(); ++i)
        if (banded[i] != whole[i]) ++differing;
    EXPECT_EQ(differing, 0);
}

// More bands than rows split each row into segments (one row of a 2048²
// reference-ao frame took 300 ms on llvmpipe): still exactly the image of
// one unsplit frame, and the first frame shows only the segment drawn.
TEST(ReferenceGLTest, SegmentsOfRowsSplitWorkWithoutChangingTheResult) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(32));
    Scene scene = makeScene(phantom, "generic", "reference-ao", 64);
    setParameter(scene, "samplesPerFrame=64");
    setParameter(scene, "stepsPerFrame=65536");  // 64 x 64 x 64 rays x 32 steps: 128 bands
    const Frame first = renderFrames(scene, 1);
    EXPECT_EQ(stat(first, "bands"), 128.0);
    EXPECT_EQ(stat(first, "bandSteps"), 65536.0);
    // The first segment is the left half of the bottom row (GL order); the
    // frame's rows start at the top, so it is the left half of the last row.
    int shown = 0;
    for (std::size_t i = 3; i < first.rgba.size(); i += 4) shown += first.rgba[i] != 0 ? 1 : 0;
    const std::size_t lastRow = static_cast<std::size_t>(first.height - 1) * first.width * 4;
    int shownInSegment = 0;
    for (int x = 0; x < first.width / 2; ++x)
        shownInSegment += first.rgba[lastRow + static_cast<std::size_t>(x) * 4 + 3] != 0 ? 1 : 0;
    EXPECT_EQ(shownInSegment, first.width / 2);  // opaque background: alpha 1 once sampled
    EXPECT_EQ(shown, shownInSegment) << "pixels outside the first segment showed a sample";
    // The bands in between are not shown (the server keeps them back): with
    // Scene::imageOnBatchEnd they are drawn without an image or readback,
    // and the band that completes the batch has its image.
    scene.imageOnBatchEnd = true;
    for (int frame = 1; frame < 127; ++frame)
        EXPECT_TRUE(renderFrames(scene, 1).rgba.empty()) << "band " << frame;
    const Frame banded = renderFrames(scene, 1);
    scene.imageOnBatchEnd = false;
    ASSERT_FALSE(banded.rgba.empty());
    EXPECT_EQ(stat(banded, "samples"), 64.0);
    const std::vector<glm::vec4> bandedMean = accumulatorFor(scene)->readMean();

    sharedRenderer().cache().erase(accumulationKey(scene));  // start over
    setParameter(scene, "stepsPerFrame=268435456");
    const Frame whole = renderFrames(scene, 1);
    EXPECT_EQ(stat(whole, "samples"), 64.0);
    EXPECT_EQ(bandedMean, accumulatorFor(scene)->readMean());
    EXPECT_EQ(banded.rgba, whole.rgba);
}

// With nothing to occlude or shadow, both references reduce to the
// emission-absorption baseline: the primary rays are the same.
TEST(ReferenceGLTest, UnoccludedReferencesMatchEmissionAbsorption) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    Scene ea = makeScene(phantom, "generic", "emission-absorption", 64);
    const Frame baseline = renderFrames(ea, 1);
    ASSERT_GT(countForeground(baseline), 500);

    Scene ao = ea;
    ao.method = "reference-ao";
    ao.parameters = {};
    setParameter(ao, "radius=0");  // V = 1
    const auto aoDiff = compareFrames(renderFrames(ao, 4), baseline);
    Scene light = ea;
    light.method = "reference-light";
    light.parameters = {};
    light.light.intensity = 0.0f;
    setParameter(light, "ambient=1");
    const auto lightDiff = compareFrames(renderFrames(light, 4), baseline);
    std::printf("vs emission-absorption: reference-ao mean |diff| %.3f, reference-light %.3f\n",
                aoDiff.meanAbs, lightDiff.meanAbs);
    // Only the jitter differs: the references average it over batches.
    EXPECT_LE(aoDiff.meanAbs, 1.0);
    EXPECT_LE(lightDiff.meanAbs, 1.0);
}

// AO only darkens, and the images are not blank.
TEST(ReferenceGLTest, PhantomImagesAreSensible) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    Scene scene = makeScene(phantom, "generic", "reference-ao", 64);
    setParameter(scene, "output=ao");
    const Frame ao = renderFrames(scene, 4);
    double sum = 0.0;
    int dark = 0;
    for (std::size_t i = 0; i < ao.rgba.size(); i += 4) {
        sum += ao.rgba[i];
        if (ao.rgba[i] < 200) ++dark;
    }
    EXPECT_GT(dark, 200);               // occluded points exist
    EXPECT_LT(sum / (64 * 64), 255.0);  // and none brighter than unoccluded

    Scene light = makeScene(phantom, "generic", "reference-light", 64);
    light.light.type = LightType::Directional;
    light.light.direction = glm::normalize(glm::vec3(0.3f, -1.0f, -0.5f));
    EXPECT_GT(countForeground(renderFrames(light, 2)), 500);
}

// One frame's cost stays bounded (no GPU watchdog): 128x128, 16 directions
// of 32 steps.
TEST(ReferenceGLTest, FrameCostIsBounded) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(64));
    for (const char* method : {"reference-ao", "reference-light"}) {
        Scene scene = makeScene(phantom, "generic", method, 128);
        renderFrames(scene, 1);  // structures and programs
        const auto start = std::chrono::steady_clock::now();
        const Frame frame = renderFrames(scene, 1);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        std::printf("[%s] 128x128 frame: %.1f ms wall, %.1f ms gpu, %.0f samples/pixel/frame\n",
                    method, ms, frame.gpuMs, stat(frame, "samples") / 2.0);
        EXPECT_LT(ms, 1500.0) << method;
    }
}

// Not run by default (about 20 s on llvmpipe): frame times over one whole
// batch at 512x512, where the batch is split into bands. Run with
// --gtest_also_run_disabled_tests --gtest_filter='*FrameCostAt512*'.
TEST(ReferenceGLTest, DISABLED_FrameCostAt512) {
    static auto phantom = std::make_shared<const Volume>(makeSheppLoganPhantom(128));
    for (const char* method : {"reference-ao", "reference-light"}) {
        Scene scene = makeScene(phantom, "generic", method, 512);
        const double bands = stat(renderFrames(scene, 1), "bands");  // builds structures
        double worst = 0.0, total = 0.0;
        for (int frame = 0; frame < static_cast<int>(bands); ++frame) {
            const auto start = std::chrono::steady_clock::now();
            renderFrames(scene, 1);
            const double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                    .count();
            worst = std::max(worst, ms);
            total += ms;
        }
        std::printf("[%s] 512x512: %.0f frames (bands) per batch, %.1f ms mean, %.1f ms max\n",
                    method, bands, total / bands, worst);
    }
}

}  // namespace
}  // namespace obscura
