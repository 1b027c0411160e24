// Rendering bricked volumes (docs/large-volumes.md, "Rendering bricked
// volumes"): a volume is written to a raw file, converted to a brick
// pyramid by the real converter, and drawn through the GPU brick pool;
// images are compared with the unbricked renderer of the same volume.
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "GlTestSupport.h"
#include "obscura/bricks/PyramidBuilder.h"
#include "obscura/render/BrickedVolume.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::countForeground;
using test::makeScene;
using test::renderOk;
using test::sharedRenderer;
using test::statOf;
using test::topDownScene;
using test::volumeFrom;

// Raw files and pyramids of this run, removed when the binary exits.
std::filesystem::path scratchDir() {
    struct Dir {
        std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("obscura-bricked-gltest-" + std::to_string(::getpid()));
        ~Dir() {
            std::error_code ignored;
            std::filesystem::remove_all(path, ignored);
        }
    };
    static const Dir dir;
    std::filesystem::create_directories(dir.path);
    return dir.path;
}

// The pyramid of `volume` (written as raw, converted by buildPyramid).
std::shared_ptr<BrickedVolume> brickVolume(const Volume& volume, const std::string& name,
                                           BrickedRenderOptions options = {},
                                           int apron = PyramidBuildOptions{}.apron) {
    const glm::ivec3 d = volume.dims;
    const auto raw =
        scratchDir() / (name + "_" + std::to_string(d.x) + "x" + std::to_string(d.y) + "x" +
                        std::to_string(d.z) + "_" + scalarTypeName(volume.type) + ".raw");
    {
        std::ofstream out(raw, std::ios::binary);
        out.write(reinterpret_cast<const char*>(volume.voxels.data()),
                  static_cast<std::streamsize>(volume.voxels.size()));
    }
    auto source = MappedVolumeFile::open(raw);
    EXPECT_TRUE(source) << (source ? "" : source.message());
    const auto cache = scratchDir() / (name + ".obpyr");
    PyramidBuildOptions build;
    build.spacing = volume.spacing;
    build.apron = apron;
    auto built = buildPyramid(*source, cache, build);
    EXPECT_TRUE(built) << (built ? "" : built.message());
    auto file = PyramidFile::open(cache);
    EXPECT_TRUE(file) << (file ? "" : file.message());
    auto bricked = std::make_shared<BrickedVolume>(
        std::make_shared<const PyramidFile>(std::move(*file)), std::size_t{64} << 20);
    bricked->options = options;
    return bricked;
}

// `scene` drawn from `bricked`, with its own cache identity.
Scene brickedScene(Scene scene, std::shared_ptr<BrickedVolume> bricked, std::uint64_t id) {
    scene.bricked = std::move(bricked);
    scene.volumeId ^= id * 0x9E3779B97F4A7C15ull;
    return scene;
}

// Frames until the pool reports nothing missing (bounded), all of them.
std::vector<Frame> renderUntilComplete(const Scene& scene, int maxFrames = 200) {
    std::vector<Frame> frames;
    for (int i = 0; i < maxFrames; ++i) {
        frames.push_back(renderOk(scene));
        if (frames.back().stats.count("bricksMissing") == 0) return frames;  // not bricked
        if (frames.back().stats.at("converged") >= 1.0) return frames;
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    ADD_FAILURE() << "no complete frame after " << frames.size() << " frames";
    return frames;
}

// f rises along x + y + z between two flat ends (so every level keeps the
// range), 16-bit: bricks meet in every axis, and the end regions give
// constant bricks.
std::shared_ptr<const Volume> diagonalRamp(glm::ivec3 dims, ScalarType type = ScalarType::UInt16) {
    auto v = std::make_shared<Volume>(dims, type);
    v->modality = "synthetic";
    const double top = type == ScalarType::UInt8 ? 250.0 : 50000.0;
    const double span = dims.x + dims.y + dims.z - 60.0;
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                v->setValue(x, y, z, std::clamp((x + y + z - 30.0) / span, 0.0, 1.0) * top);
    return v;
}

// Opacity rising over f in [from, to] and zero elsewhere, away from the
// ramp's flat ends: there a coarser level's box filter rounds the kink,
// which is filtering, not a seam.
TransferFunction windowTf(double from = 0.1, double to = 0.85) {
    auto tf = TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)},
                                            {from, glm::vec4(0.0f)},
                                            {to, glm::vec4(1.0f, 0.8f, 0.6f, 0.03f)},
                                            {to + 0.01, glm::vec4(0.0f)},
                                            {1.0, glm::vec4(0.0f)}});
    EXPECT_TRUE(tf);
    return *tf;
}

// The largest |a - b| of any channel over pixels at least `margin` pixels
// from the image's edges (the top-down views map one pixel to one voxel).
int maxAbsInside(const Frame& a, const Frame& b, int margin) {
    int worst = 0;
    for (int y = margin; y < a.height - margin; ++y)
        for (int x = margin; x < a.width - margin; ++x)
            for (int c = 0; c < 3; ++c) {
                const std::size_t i = (static_cast<std::size_t>(y) * a.width + x) * 4 + c;
                worst = std::max(worst, std::abs(a.rgba[i] - b.rgba[i]));
            }
    return worst;
}

// Tolerances (0..255 per channel). EA on identical voxels differs only by
// the 16-bit texel quantisation of the range mapping: at most 2. A coarser
// level reproduces a linear ramp (its box filter is centred on the coarse
// voxel) and marches a step 2^level times longer: at most 4, except within 2^level + 1
// voxels of the volume's faces, where clamping to the border voxel of a
// coarser level differs from clamping to level 0's (filtering, not seams;
// a seam or an apron fault shows as a line of errors through the interior).
constexpr int EA_MAX_ABS = 2;
constexpr int LEVEL_MAX_ABS = 4;
int levelMargin(int level) {
    return (1 << level) + 1;
}

TEST(BrickedGLTest, RampHasNoSeamsAcrossBricksWhileRefining) {
    const auto ramp = diagonalRamp({140, 140, 70});
    const Scene plain = topDownScene(ramp, "emission-absorption", windowTf(), 140);
    const Frame reference = renderOk(plain);
    ASSERT_GT(countForeground(reference), 140 * 100);
    const Scene scene = brickedScene(plain, brickVolume(*ramp, "ramp"), 1);
    const std::vector<Frame> frames = renderUntilComplete(scene);
    ASSERT_GE(frames.size(), 2u) << "the first frame cannot have had its fine bricks";
    // Coarse to fine: the first frame is the coarsest level (resident), and
    // finer levels are drawn while some of their bricks are still missing.
    EXPECT_EQ(statOf(frames.front(), "brickLevel"), scene.bricked->levelCount() - 1);
    double missing = 0.0;
    for (const Frame& f : frames) missing = std::max(missing, statOf(f, "bricksMissing"));
    EXPECT_GT(missing, 0.0);
    // Every frame, coarse fallbacks and mixed levels included, matches.
    const int coarsest = scene.bricked->levelCount() - 1;
    for (std::size_t i = 0; i + 1 < frames.size(); ++i)
        EXPECT_LE(maxAbsInside(frames[i], reference, levelMargin(coarsest)), LEVEL_MAX_ABS)
            << "frame " << i;
    EXPECT_LE(compareFrames(frames.back(), reference, 1).maxAbs, EA_MAX_ABS);
    EXPECT_EQ(statOf(frames.back(), "brickLevel"), 0.0);
}

TEST(BrickedGLTest, RampMatchesAtEveryLevel) {
    const auto ramp = diagonalRamp({140, 140, 70});
    const Scene plain = topDownScene(ramp, "emission-absorption", windowTf(), 140);
    const Frame reference = renderOk(plain);
    const auto bricked = brickVolume(*ramp, "ramp-levels");
    for (int level = 0; level < bricked->levelCount(); ++level) {
        Scene scene = brickedScene(plain, bricked, 2);
        scene.settings.minBrickLevel = level;
        const Frame frame = renderUntilComplete(scene).back();
        EXPECT_EQ(statOf(frame, "brickLevel"), level);
        if (level == 0)
            EXPECT_LE(compareFrames(frame, reference, 1).maxAbs, EA_MAX_ABS);
        else
            EXPECT_LE(maxAbsInside(frame, reference, levelMargin(level)), LEVEL_MAX_ABS)
                << "level " << level;
    }
}

std::shared_ptr<const Volume> phantom16() {
    static auto volume = std::make_shared<const Volume>(test::sheppLoganInt16(100));
    return volume;
}

std::shared_ptr<const Volume> phantom8() {
    static auto volume = std::make_shared<const Volume>(makeSheppLoganPhantom(100));
    return volume;
}

// Phong's gradient: the unbricked renderer interpolates central differences
// stored per voxel (8 bits for 8-bit data), the bricked one takes central
// differences of interpolated samples: shading differs slightly, most on
// thin shells.
constexpr double PHONG_MEAN_ABS = 1.5;
constexpr int PHONG_MAX_ABS = 40;

TEST(BrickedGLTest, MatchesUnbrickedEmissionAbsorptionAndPhong) {
    int id = 10;
    for (const auto& [name, volume] :
         {std::pair{"int16", phantom16()}, std::pair{"uint8", phantom8()}}) {
        const auto bricked = brickVolume(*volume, std::string("phantom-") + name);
        for (const char* method : {"emission-absorption", "phong"}) {
            const Scene plain = makeScene(volume, "generic", method, 96);
            const Frame reference = renderOk(plain);
            ASSERT_GT(countForeground(reference), 1000) << name << " " << method;
            const Frame frame = renderUntilComplete(brickedScene(plain, bricked, ++id)).back();
            EXPECT_EQ(statOf(frame, "brickLevel"), 0.0);
            const auto d = compareFrames(frame, reference, 8);
            if (std::string(method) == "phong") {
                EXPECT_LE(d.meanAbs, PHONG_MEAN_ABS) << name;
                EXPECT_LE(d.maxAbs, PHONG_MAX_ABS) << name;
            } else {
                EXPECT_LE(d.maxAbs, EA_MAX_ABS) << name;
            }
        }
    }
}

// Phong's gradient taps stay in the sample's slot with a two-voxel apron
// (the default) and look each brick up with one: the same image.
TEST(BrickedGLTest, PhongIsTheSameWithEitherApron) {
    int id = 30;
    for (const auto& [name, volume] :
         {std::pair{"int16", phantom16()}, std::pair{"uint8", phantom8()}}) {
        const Scene plain = makeScene(volume, "generic", "phong", 96);
        const Frame one =
            renderUntilComplete(
                brickedScene(plain, brickVolume(*volume, std::string("apron1-") + name, {}, 1),
                             ++id))
                .back();
        const Frame two =
            renderUntilComplete(
                brickedScene(plain, brickVolume(*volume, std::string("apron2-") + name, {}, 2),
                             ++id))
                .back();
        ASSERT_GT(countForeground(one), 1000) << name;
        const auto d = compareFrames(two, one, 8);
        EXPECT_LE(d.meanAbs, 0.05) << name;
        EXPECT_LE(d.maxAbs, 2) << name;
    }
}

// Two TFs whose visible bricks each fit a 6-slot pool but not together:
// switching between them evicts, and every complete frame still matches.
TEST(BrickedGLTest, EvictionUnderATinyPoolStillRendersCorrectly) {
    const auto ramp = diagonalRamp({600, 20, 20}, ScalarType::UInt8);
    BrickedRenderOptions options;
    options.poolBytes = 6 * 64 * 64 * 64;  // 6 slots of 8-bit bricks
    const auto bricked = brickVolume(*ramp, "evict", options);
    std::uint64_t evictions = 0;
    for (int round = 0; round < 4; ++round) {
        const bool first = round % 2 == 0;
        Scene plain = topDownScene(ramp, "emission-absorption",
                                   first ? windowTf(0.1, 0.2) : windowTf(0.7, 0.8), 20);
        plain.viewport = {600, 20};
        const Frame reference = renderOk(plain);
        ASSERT_GT(countForeground(reference), 1000);
        const std::vector<Frame> frames = renderUntilComplete(brickedScene(plain, bricked, 50));
        const Frame& frame = frames.back();
        // The atlas started with the pinned level's slots and grew to its cap.
        if (round == 0) {
            EXPECT_LT(statOf(frames.front(), "brickSlotsAllocated"), 6.0);
        }
        EXPECT_EQ(statOf(frame, "brickSlotsAllocated"), 6.0) << "round " << round;
        EXPECT_EQ(statOf(frame, "brickSlots"), 6.0);
        EXPECT_EQ(statOf(frame, "brickLevel"), 0.0) << "round " << round;
        EXPECT_LE(compareFrames(frame, reference, 1).maxAbs, EA_MAX_ABS) << "round " << round;
        evictions = static_cast<std::uint64_t>(statOf(frame, "brickEvictions"));
    }
    EXPECT_GT(evictions, 0u);
}

double poolBytesOf(const Frame& frame) {
    for (const StructureUse& use : frame.structures)
        if (use.key.find("brick-pool") != std::string::npos) return static_cast<double>(use.bytes);
    return -1.0;
}

// A pool under a large budget allocates the pinned level's slots, not the
// budget (llvmpipe zero-fills a texture when it is allocated), and grows as
// bricks arrive: its frames match a pool allocated whole, and the bytes it
// reports are what it holds.
TEST(BrickedGLTest, TheAtlasStartsSmallAndGrowsToTheBricksItNeeds) {
    const auto ramp = diagonalRamp({250, 250, 120}, ScalarType::UInt8);
    const Scene plain = topDownScene(ramp, "emission-absorption", windowTf(), 250);
    const Frame reference = renderOk(plain);
    constexpr std::size_t SLOT = 64 * 64 * 64;  // bytes of an 8-bit brick
    BrickedRenderOptions growing;
    growing.poolBytes = 256 * SLOT;
    BrickedRenderOptions whole = growing;
    whole.poolInitialBytes = whole.poolBytes;
    const std::vector<Frame> grown =
        renderUntilComplete(brickedScene(plain, brickVolume(*ramp, "grow", growing), 80));
    const std::vector<Frame> full =
        renderUntilComplete(brickedScene(plain, brickVolume(*ramp, "grow-whole", whole), 81));
    ASSERT_GE(grown.size(), 2u);
    const double first = statOf(grown.front(), "brickSlotsAllocated");
    const double last = statOf(grown.back(), "brickSlotsAllocated");
    EXPECT_GE(first, 1.0);
    EXPECT_LE(first, 16.0);
    EXPECT_LT(poolBytesOf(grown.front()), 20.0 * SLOT);  // not the 256 slots' bytes
    // 5 x 5 x 2 bricks at level 0, more than the first allocation held.
    EXPECT_GT(last, first);
    EXPECT_GT(statOf(grown.back(), "bricksResident"), first);
    EXPECT_LE(last, 256.0);
    EXPECT_EQ(statOf(grown.back(), "brickSlots"), 256.0);
    EXPECT_EQ(statOf(full.back(), "brickSlotsAllocated"), 256.0);
    // Truthful bytes: the slots allocated, plus the page table and bits.
    EXPECT_GE(poolBytesOf(grown.back()), last * SLOT);
    EXPECT_LE(poolBytesOf(grown.back()), last * SLOT + (64u << 10));
    EXPECT_EQ(statOf(grown.back(), "brickLevel"), 0.0);
    EXPECT_EQ(compareFrames(grown.back(), full.back(), 1).maxAbs, 0);
    EXPECT_LE(compareFrames(grown.back(), reference, 1).maxAbs, EA_MAX_ABS);
}

// 8 MB of 16-bit voxels and a 2 MB pool: drawn from the finest level
// whose visible bricks fit (level 2), not refused.
TEST(BrickedGLTest, AVolumeBiggerThanThePoolRenders) {
    const auto ramp = diagonalRamp({200, 200, 100});
    BrickedRenderOptions options;
    options.poolBytes = std::size_t{2} << 20;
    const Scene plain = topDownScene(ramp, "emission-absorption", windowTf(), 200);
    const Frame reference = renderOk(plain);
    const Scene scene = brickedScene(plain, brickVolume(*ramp, "bigger", options), 60);
    const Frame frame = renderUntilComplete(scene).back();
    ASSERT_GT(ramp->byteSize(), options.poolBytes * 3);
    const double poolBytes = poolBytesOf(frame);
    EXPECT_GT(poolBytes, 0.0);
    EXPECT_LE(poolBytes, static_cast<double>(options.poolBytes +
                                             (64u << 10)));  // the atlas, page table and bits
    const int level = static_cast<int>(statOf(frame, "brickLevel"));
    EXPECT_GT(level, 0);
    EXPECT_LE(maxAbsInside(frame, reference, levelMargin(level)), LEVEL_MAX_ABS);
}

// A ball in one corner of a brick, zero elsewhere: the brick is not empty,
// but most of its cells are. The march leaps over them as the unbricked
// one leaps over its 8^3 blocks (about as many iterations), and a new TF
// reclassifies the cells (the shell, empty under the first TF, appears:
// with the first TF's cells kept, the second image is off by 103).
TEST(BrickedGLTest, EmptyCellsInsideBricksAreLeaptAndFollowTheTf) {
    const auto ball = volumeFrom(
        {124, 124, 62},
        [](int x, int y, int z) {
            const double r = glm::length(glm::dvec3(x - 22, y - 22, z - 22));
            return r < 16.0 ? 250.0 * (1.0 - r / 16.0) : 0.0;
        },
        "ball");
    const auto bricked = brickVolume(*ball, "ball");
    std::vector<Frame> images;
    int id = 0;
    for (const auto& [from, to] : {std::pair{0.6, 0.95}, std::pair{0.05, 0.4}}) {
        auto tf = TransferFunction::fromPoints({{0.0, glm::vec4(0.0f)},
                                                {from, glm::vec4(0.0f)},
                                                {to, glm::vec4(1.0f, 0.8f, 0.6f, 0.5f)},
                                                {to + 0.01, glm::vec4(0.0f)},
                                                {1.0, glm::vec4(0.0f)}});
        ASSERT_TRUE(tf);
        Scene plain = makeScene(ball, "generic", "emission-absorption", 96);
        plain.transferFunction = *tf;
        plain.settings.countRaySamples = true;
        const Frame reference = renderOk(plain);
        ASSERT_GT(countForeground(reference), 20);
        // One pool for both TFs (the same scene identity).
        const Frame frame = renderUntilComplete(brickedScene(plain, bricked, 90)).back();
        ++id;
        EXPECT_EQ(statOf(frame, "brickLevel"), 0.0);
        EXPECT_LE(compareFrames(frame, reference, 1).maxAbs, EA_MAX_ABS) << "TF " << id;
        const double unbricked = statOf(reference, "rayIterations");
        ASSERT_GT(unbricked, 0.0);
        // Measured: skipping whole bricks only (the cells' bits cleared),
        // 10.9x and 4.7x the unbricked iterations; with cells 1.9x and 1.4x
        // (the unbricked march leaps over several empty blocks at once).
        EXPECT_GT(statOf(frame, "rayIterations"), 0.0);
        EXPECT_LE(statOf(frame, "rayIterations"), 2.5 * unbricked) << "TF " << id;
        images.push_back(frame);
    }
    EXPECT_GT(compareFrames(images[0], images[1], 1).maxAbs, 40);  // the TFs show different parts
}

// Methods that need the whole volume draw the proxy (the finest level that
// fits one texture under the budget given) and say which level it is.
TEST(BrickedGLTest, EveryMethodRunsOnABrickedVolume) {
    const auto bricked = brickVolume(*phantom8(), "every-method");
    // 100^3 bytes do not fit 200 000: level 1 (50^3) does.
    auto proxy = bricked->makeProxy(2048, 200000);
    ASSERT_TRUE(proxy);
    ASSERT_EQ(bricked->proxyLevel(), 1);
    for (const auto& method : sharedRenderer().methods()) {
        const std::string name(method->name());
        Scene scene = brickedScene(makeScene(*proxy, "generic", name, 48), bricked, 70);
        const Frame frame = renderUntilComplete(scene).back();
        if (frame.rgba.empty()) continue;  // reported by renderOk
        EXPECT_GT(countForeground(frame), 100) << name;
        if (name == "emission-absorption" || name == "phong")
            EXPECT_EQ(statOf(frame, "brickLevel"), 0.0) << name;
        else
            EXPECT_EQ(statOf(frame, "proxyLevel"), 1.0) << name;
    }
}

}  // namespace
}  // namespace obscura
