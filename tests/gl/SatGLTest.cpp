// Summed-area tables (diaz2010 Eq. 9, docs/methods/vom.md, docs/methods/dsat3d.md): box
// sums read through shaders/sat_lookup.glsl, the code the renderers use,
// equal CPU box sums exactly, also after the table entries wrapped around
// 2^32 many times (a 512^3 16-bit volume of mostly 65535 sums to ~2^43).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "obscura/gpu/GlProgram.h"
#include "obscura/render/RenderContext.h"
#include "obscura/volume/Volume.h"
#include "obscura/volume/VolumeLoader.h"
#include "render/ShaderBindings.h"
#include "render/VolumeTexture.h"
#include "render/sat/DensitySat.h"
#include "render/sat/ScreenSat.h"

namespace obscura {
namespace {

// The exact sum of the voxels in the inclusive box [lo, hi], clamped to the
// volume (what the SAT lookup must reproduce).
std::uint64_t cpuBoxSum(const std::uint16_t* voxels, glm::ivec3 d, glm::ivec4 lo4, glm::ivec4 hi4) {
    const glm::ivec3 lo = glm::max(glm::ivec3(lo4), glm::ivec3(0));
    const glm::ivec3 hi = glm::min(glm::ivec3(hi4), d - 1);
    std::uint64_t sum = 0;
    for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x)
                sum += voxels[(static_cast<std::size_t>(z) * d.y + y) * d.x + x];
    return sum;
}

// Binds a density table where sat_lookup.glsl reads it (0 unbinds).
void bindDensitySat(GLuint texture) {
    glBindImageTexture(IMAGE_SAT, texture, 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
}

// Box sums of `boxes` (lo, hi inclusive pairs) from the bound table, on the GPU.
std::vector<glm::uvec2> gpuBoxSums(const std::vector<glm::ivec4>& boxes, bool threeD) {
    std::vector<ShaderDefine> defines;
    if (threeD) defines.push_back({"SAT_3D", "1"});
    auto program = GlProgram::build({{GL_COMPUTE_SHADER, "sat_box_query.comp"}}, defines);
    EXPECT_TRUE(program) << program.message();
    if (!program) return {};
    const int count = static_cast<int>(boxes.size() / 2);
    GlBuffer in = createBuffer();
    glNamedBufferData(in.id(), static_cast<GLsizeiptr>(boxes.size() * sizeof(glm::ivec4)),
                      boxes.data(), GL_STATIC_DRAW);
    GlBuffer out = createBuffer();
    glNamedBufferData(out.id(), static_cast<GLsizeiptr>(count * sizeof(glm::uvec2)), nullptr,
                      GL_DYNAMIC_READ);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, in.id());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, out.id());
    program->use();
    program->set("uCount", count);
    glDispatchCompute(static_cast<GLuint>((count + 63) / 64), 1, 1);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    std::vector<glm::uvec2> sums(static_cast<std::size_t>(count));
    glGetNamedBufferSubData(out.id(), 0, static_cast<GLsizeiptr>(sums.size() * sizeof(glm::uvec2)),
                            sums.data());
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, 0);
    glUseProgram(0);
    return sums;
}

// Mostly 65535 (the worst case for bit growth) with a sprinkling of
// arbitrary values and zeros, so box sums are not multiples of one value.
std::uint16_t extremeValue(std::uint32_t i) {
    std::uint32_t h = i * 2654435761u;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    if (h % 5 == 0) return static_cast<std::uint16_t>(h >> 16);
    if (h % 11 == 0) return 0;
    return 65535;
}

TEST(SatGLTest, DensitySat512Cubed16BitBoxSumsAreExact) {
    const glm::ivec3 d(512, 512, 512);
    Volume volume(d, ScalarType::UInt16);
    volume.name = "extreme";
    auto* voxels = volume.dataAs<std::uint16_t>();
    const std::size_t n = volume.voxelCount();
    std::uint64_t total = 0;
    for (std::size_t i = 0; i < n; ++i) {
        voxels[i] = extremeValue(static_cast<std::uint32_t>(i));
        total += voxels[i];
    }
    voxels[0] = 0;  // value range exactly [0, 65535]: the texture keeps the raw values
    voxels[1] = 65535;
    volume.invalidateCache();
    ASSERT_GT(total, std::uint64_t{1} << 40);  // the table's entries wrap ~2^11 times

    auto texture = VolumeTexture::create(volume);
    ASSERT_TRUE(texture) << texture.message();

    // Boxes of edge up to 40 (the largest octant dsat3d allows) anywhere,
    // including the far corner where the prefix sums are largest, boxes
    // crossing the borders (clipped, outside counts 0), and one 48^3 box
    // whose true sum exceeds 2^32: exact modulo 2^32 only.
    std::mt19937 rng(6);
    std::vector<glm::ivec4> boxes;
    auto addBox = [&](glm::ivec3 lo, glm::ivec3 hi) {
        boxes.emplace_back(lo, 0);
        boxes.emplace_back(hi, 0);
    };
    addBox({472, 472, 472}, {511, 511, 511});
    addBox({0, 0, 0}, {39, 39, 39});
    addBox({-10, 500, 300}, {20, 530, 339});
    addBox({464, 464, 464}, {511, 511, 511});  // 48^3
    for (int k = 0; k < 60; ++k) {
        glm::ivec3 edge(1 + static_cast<int>(rng() % 40), 1 + static_cast<int>(rng() % 40),
                        1 + static_cast<int>(rng() % 40));
        glm::ivec3 lo(static_cast<int>(rng() % 540) - 20, static_cast<int>(rng() % 540) - 20,
                      static_cast<int>(rng() % 540) - 20);
        addBox(lo, lo + edge - 1);
    }
    std::vector<std::uint64_t> expected;
    for (std::size_t k = 0; k < boxes.size() / 2; ++k)
        expected.push_back(cpuBoxSum(voxels, d, boxes[2 * k], boxes[2 * k + 1]));
    ASSERT_GT(expected[3], std::uint64_t{0xFFFFFFFF});  // too big for 32 bits

    // Both build paths: compute passes (what a GPU runs) and CPU threads
    // (the default on llvmpipe).
    for (SatBuildPath path : {SatBuildPath::Gpu, SatBuildPath::Cpu}) {
        SCOPED_TRACE(path == SatBuildPath::Gpu ? "GPU build" : "CPU build");
        auto sat = DensitySat::build(**texture, path);
        ASSERT_TRUE(sat) << sat.message();
        EXPECT_EQ((*sat)->memoryBytes(), n * 4);
        EXPECT_EQ((*sat)->quantMax(), 65535.0f);
        std::printf("512^3 16-bit DSAT3D build (%s): %.0f ms\n",
                    path == SatBuildPath::Gpu ? "GPU passes" : "CPU threads", (*sat)->buildMs());
        bindDensitySat((*sat)->texture().id());
        const auto sums = gpuBoxSums(boxes, true);
        bindDensitySat(0);
        ASSERT_EQ(sums.size(), expected.size());
        for (std::size_t k = 0; k < sums.size(); ++k) {
            if (k == 3) {
                EXPECT_EQ(sums[k].x, static_cast<std::uint32_t>(expected[k]));  // mod 2^32
            } else {
                ASSERT_LE(expected[k], std::uint64_t{0xFFFFFFFF});
                EXPECT_EQ(sums[k].x, expected[k]) << "box " << k;
            }
        }
    }
}

class SatScheduleGLTest : public ::testing::TestWithParam<ScanSchedule> {};

TEST_P(SatScheduleGLTest, ScreenSatBoxSumsAreExactAfterWrapAround) {
    // Odd sizes: lines split unevenly over the scan's 64 threads.
    const int w = 517;
    const int h = 389;
    auto created = ScreenSat::create(w, h);
    ASSERT_TRUE(created.ok()) << created.message();
    const std::shared_ptr<ScreenSat> sat = *created;
    std::vector<glm::uvec2> input(static_cast<std::size_t>(w) * h);
    for (std::size_t i = 0; i < input.size(); ++i) {
        const std::uint16_t v = extremeValue(static_cast<std::uint32_t>(i) + 17u);
        input[i] = glm::uvec2(v, v != 0 ? 1u : 0u);  // closeness and count, as vom writes
    }
    glTextureSubImage2D(sat->sat().id(), 0, 0, 0, w, h, GL_RG_INTEGER, GL_UNSIGNED_INT,
                        input.data());
    ProgramCache programs;
    ASSERT_TRUE(sat->build(programs, GetParam()));

    std::uint64_t total = 0;
    for (const glm::uvec2& v : input) total += v.x;
    ASSERT_GT(total, std::uint64_t{1} << 33);  // the last entries wrapped

    std::mt19937 rng(7);
    std::vector<glm::ivec4> boxes;
    auto addBox = [&](glm::ivec2 lo, glm::ivec2 hi) {
        boxes.emplace_back(lo, 0, 0);
        boxes.emplace_back(hi, 0, 0);
    };
    addBox({w - 255, h - 255}, {w - 1, h - 1});  // the largest region vom allows
    addBox({0, 0}, {0, 0});                      // one pixel: vom reads its own depth so
    addBox({-30, -30}, {30, 30});                // clipped at the corner
    for (int k = 0; k < 200; ++k) {
        const int s = static_cast<int>(rng() % 65);
        glm::ivec2 c(static_cast<int>(rng() % w), static_cast<int>(rng() % h));
        addBox(c - s, c + s);
    }
    glBindTextureUnit(BINDING_VOM_SAT, sat->sat().id());
    const auto sums = gpuBoxSums(boxes, false);
    ASSERT_EQ(sums.size(), boxes.size() / 2);
    for (std::size_t k = 0; k < sums.size(); ++k) {
        const glm::ivec2 lo = glm::max(glm::ivec2(boxes[2 * k]), glm::ivec2(0));
        const glm::ivec2 hi = glm::min(glm::ivec2(boxes[2 * k + 1]), glm::ivec2(w, h) - 1);
        std::uint64_t depth = 0;
        std::uint64_t count = 0;
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x) {
                depth += input[static_cast<std::size_t>(y) * w + x].x;
                count += input[static_cast<std::size_t>(y) * w + x].y;
            }
        EXPECT_EQ(sums[k].x, depth) << "box " << k;
        EXPECT_EQ(sums[k].y, count) << "box " << k;
    }
    glBindTextureUnit(BINDING_VOM_SAT, 0);
}

std::string scheduleName(const ::testing::TestParamInfo<ScanSchedule>& schedule) {
    return schedule.param == ScanSchedule::Workgroup ? "Workgroup" : "Sequential";
}

INSTANTIATE_TEST_SUITE_P(Schedules, SatScheduleGLTest,
                         ::testing::Values(ScanSchedule::Workgroup, ScanSchedule::Sequential),
                         scheduleName);

// A density-table build: where, and (on the GPU) the x pass's schedule.
struct DensitySatBuild {
    SatBuildPath path;
    ScanSchedule schedule;
    const char* name;
};

void PrintTo(const DensitySatBuild& build, std::ostream* out) {
    *out << build.name;
}

class DensitySatBuildGLTest : public ::testing::TestWithParam<DensitySatBuild> {};

// A 16-bit volume of values scrambled over 0..65535 (extremeValue from `offset`).
Volume scrambledVolume(glm::ivec3 d, std::uint32_t offset) {
    Volume volume(d, ScalarType::UInt16);
    auto* voxels = volume.dataAs<std::uint16_t>();
    for (std::size_t i = 0; i < volume.voxelCount(); ++i)
        voxels[i] = extremeValue(static_cast<std::uint32_t>(i) + offset);
    volume.invalidateCache();
    return volume;
}

// The box from `farCorner` to the volume's last voxel, then `count` random
// boxes of edge 1..40 anywhere over `d` and up to 10 voxels beyond it, as
// (lo, hi) pairs.
std::vector<glm::ivec4> randomBoxes(glm::ivec3 d, glm::ivec3 farCorner, unsigned seed, int count) {
    std::vector<glm::ivec4> boxes{glm::ivec4(farCorner, 0), glm::ivec4(d - 1, 0)};
    std::mt19937 rng(seed);
    auto below = [&](int n) { return static_cast<int>(rng() % static_cast<unsigned>(n)); };
    for (int k = 0; k < count; ++k) {
        const glm::ivec3 edge(1 + below(40), 1 + below(40), 1 + below(40));
        const glm::ivec3 lo(below(d.x + 20) - 10, below(d.y + 20) - 10, below(d.z + 20) - 10);
        boxes.emplace_back(lo, 0);
        boxes.emplace_back(lo + edge - 1, 0);
    }
    return boxes;
}

// The box sums of `sat` for (lo, hi) pairs, through the GPU lookup.
std::vector<glm::uvec2> tableBoxSums(const DensitySat& sat, const std::vector<glm::ivec4>& boxes) {
    glBindImageTexture(IMAGE_SAT, sat.texture().id(), 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
    auto sums = gpuBoxSums(boxes, true);
    glBindImageTexture(IMAGE_SAT, 0, 0, GL_TRUE, 0, GL_READ_ONLY, GL_R32UI);
    return sums;
}

// Every build (GPU with either x-pass schedule, CPU threads) on a volume
// whose table wraps (~2^35 in total), with odd sizes.
TEST_P(DensitySatBuildGLTest, BoxSumsAreExactAfterWrapAround) {
    const glm::ivec3 d(131, 77, 61);
    Volume volume = scrambledVolume(d, 5u);
    auto* voxels = volume.dataAs<std::uint16_t>();
    voxels[0] = 0;
    voxels[1] = 65535;
    volume.invalidateCache();
    auto texture = VolumeTexture::create(volume);
    ASSERT_TRUE(texture) << texture.message();
    auto sat = DensitySat::build(**texture, GetParam().path, GetParam().schedule);
    ASSERT_TRUE(sat) << sat.message();
    // The first box is the far corner's 40^3.
    const auto boxes = randomBoxes(d, glm::ivec3(91, 37, 21), 9, 100);
    const auto sums = tableBoxSums(**sat, boxes);
    ASSERT_EQ(sums.size(), boxes.size() / 2);
    for (std::size_t k = 0; k < sums.size(); ++k) {
        const std::uint64_t expected = cpuBoxSum(voxels, d, boxes[2 * k], boxes[2 * k + 1]);
        EXPECT_EQ(sums[k].x, expected) << "box " << k;
    }
}

// dsat3d's table=opacity: a table of a value per quantised scalar (here a
// scrambled one up to 65535, as 16-bit opacities) instead of the scalar,
// exact after wrap-around on every build path; a map that misses values or
// exceeds its 1 is refused.
TEST_P(DensitySatBuildGLTest, ValueMappedBoxSumsAreExact) {
    const glm::ivec3 d(67, 45, 39);
    Volume volume = scrambledVolume(d, 11u);
    const auto* voxels = volume.dataAs<std::uint16_t>();
    auto texture = VolumeTexture::create(volume);
    ASSERT_TRUE(texture) << texture.message();
    SatValueMap map;
    map.values.resize(65536);
    for (std::uint32_t q = 0; q < 65536; ++q) map.values[q] = (q * 2654435761u) >> 16;
    auto sat = DensitySat::build(**texture, GetParam().path, GetParam().schedule, &map);
    ASSERT_TRUE(sat) << sat.message();
    EXPECT_EQ((*sat)->quantMax(), 65535.0f);

    // The first box: 40^3 of up to 65535 each, near 2^32.
    const auto boxes = randomBoxes(d, glm::ivec3(27, 5, 0), 10, 60);
    const auto sums = tableBoxSums(**sat, boxes);
    ASSERT_EQ(sums.size(), boxes.size() / 2);
    std::vector<std::uint16_t> mapped(volume.voxelCount());
    for (std::size_t i = 0; i < mapped.size(); ++i)
        mapped[i] = static_cast<std::uint16_t>(map.values[voxels[i]]);
    for (std::size_t k = 0; k < sums.size(); ++k)
        EXPECT_EQ(sums[k].x, cpuBoxSum(mapped.data(), d, boxes[2 * k], boxes[2 * k + 1]))
            << "box " << k;

    SatValueMap shortMap;
    shortMap.values.resize(256);
    EXPECT_FALSE(DensitySat::build(**texture, GetParam().path, GetParam().schedule, &shortMap));
    map.quantMax = 1000.0f;
    EXPECT_FALSE(DensitySat::build(**texture, GetParam().path, GetParam().schedule, &map));
}

INSTANTIATE_TEST_SUITE_P(
    BuildPaths, DensitySatBuildGLTest,
    ::testing::Values(DensitySatBuild{SatBuildPath::Gpu, ScanSchedule::Workgroup, "GpuWorkgroup"},
                      DensitySatBuild{SatBuildPath::Gpu, ScanSchedule::Sequential, "GpuSequential"},
                      DensitySatBuild{SatBuildPath::Cpu, ScanSchedule::Auto, "Cpu"}),
    [](const ::testing::TestParamInfo<DensitySatBuild>& build) { return build.param.name; });

// Real data: the 256^3 bonsai's table gives the CPU's box sums. Prints the
// load and build times (diaz2010 claims build < load; see
// docs/methods/dsat3d.md), asserting only correctness.
TEST(SatGLTest, DensitySatOfBonsaiMatchesCpuBoxSums) {
    const std::filesystem::path path = std::filesystem::path(OBSCURA_DATA_DIR) / "bonsai.nii.gz";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
    const auto loadStart = std::chrono::steady_clock::now();
    auto volume = loadVolume(path);
    ASSERT_TRUE(volume) << volume.message();
    const double loadMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - loadStart)
            .count();
    ASSERT_EQ(volume->type, ScalarType::UInt8);
    auto texture = VolumeTexture::create(*volume);
    ASSERT_TRUE(texture) << texture.message();
    auto gpu = DensitySat::build(**texture, SatBuildPath::Gpu);
    ASSERT_TRUE(gpu) << gpu.message();
    auto cpu = DensitySat::build(**texture, SatBuildPath::Cpu);
    ASSERT_TRUE(cpu) << cpu.message();
    const auto& g = (*gpu)->stepMs();
    const auto& c = (*cpu)->stepMs();
    std::printf(
        "bonsai %dx%dx%d: load %.0f ms; DSAT3D build on GPU passes %.0f ms (x %.0f, y %.0f, "
        "z %.0f), on CPU threads %.0f ms (first readback %.0f, pipelined scans %.0f, last "
        "upload %.0f)\n",
        volume->dims.x, volume->dims.y, volume->dims.z, loadMs, (*gpu)->buildMs(), g[0], g[1], g[2],
        (*cpu)->buildMs(), c[0], c[1], c[2]);

    // An 8-bit texture holds the raw bytes (its rescale is in valueScale).
    const glm::ivec3 d = volume->dims;
    std::mt19937 rng(8);
    std::vector<glm::ivec4> boxes;
    for (int k = 0; k < 40; ++k) {
        glm::ivec3 edge(1 + static_cast<int>(rng() % 40), 1 + static_cast<int>(rng() % 40),
                        1 + static_cast<int>(rng() % 40));
        glm::ivec3 lo(static_cast<int>(rng() % static_cast<unsigned>(d.x)),
                      static_cast<int>(rng() % static_cast<unsigned>(d.y)),
                      static_cast<int>(rng() % static_cast<unsigned>(d.z)));
        boxes.emplace_back(lo, 0);
        boxes.emplace_back(lo + edge - 1, 0);
    }
    std::vector<std::uint64_t> expected;
    for (std::size_t k = 0; k < boxes.size() / 2; ++k) {
        const glm::ivec3 lo = glm::ivec3(boxes[2 * k]);
        const glm::ivec3 hi = glm::min(glm::ivec3(boxes[2 * k + 1]), d - 1);
        std::uint64_t sum = 0;
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x)
                    sum += static_cast<std::uint64_t>(volume->valueAt(x, y, z));
        expected.push_back(sum);
    }
    for (const auto* sat : {&*gpu, &*cpu}) {
        bindDensitySat((*sat)->texture().id());
        const auto sums = gpuBoxSums(boxes, true);
        bindDensitySat(0);
        ASSERT_EQ(sums.size(), expected.size());
        for (std::size_t k = 0; k < sums.size(); ++k)
            EXPECT_EQ(sums[k].x, expected[k])
                << (sat == &*gpu ? "GPU" : "CPU") << " build, box " << k;
    }
}

}  // namespace
}  // namespace obscura
