// The streaming pyramid converter and its cache file (docs/large-volumes.md):
// brick contents and aprons against the source volume, the box filter of
// every coarser level against an independent reference, checksums, hostile
// and damaged files, cancel and progress, the CPU brick cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <fstream>

#include "VolumeTestUtil.h"
#include "obscura/bricks/BrickCache.h"
#include "obscura/bricks/PyramidBuilder.h"
#include "obscura/bricks/PyramidCache.h"
#include "obscura/bricks/PyramidFile.h"
#include "obscura/bricks/SyntheticVolume.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

constexpr int BRICK = 16;  // small bricks: many of them, and partial ones at the edges

SyntheticVolumeSpec smallSpec(ScalarType type = ScalarType::UInt16) {
    SyntheticVolumeSpec spec;
    spec.dims = {61, 47, 33};  // odd edges: border bricks and odd halving
    spec.type = type;
    spec.seed = 7;
    return spec;
}

PyramidBuildOptions smallOptions() {
    PyramidBuildOptions o;
    o.brickSize = BRICK;
    o.apron = 1;
    o.threads = 2;
    return o;
}

// The next level by the format's rule, computed here independently: the
// rounded 2x2x2 mean, indices clamped at odd edges.
Volume halve(const Volume& v) {
    const glm::ivec3 d = v.dims;
    const glm::ivec3 n = glm::max(glm::ivec3(1), (d + 1) / 2);
    Volume out(n, v.type);
    for (int z = 0; z < n.z; ++z)
        for (int y = 0; y < n.y; ++y)
            for (int x = 0; x < n.x; ++x) {
                long long sum = 0;
                for (int k = 0; k < 8; ++k)
                    sum += static_cast<long long>(v.valueAt(std::min(2 * x + (k & 1), d.x - 1),
                                                            std::min(2 * y + (k >> 1 & 1), d.y - 1),
                                                            std::min(2 * z + (k >> 2), d.z - 1)));
                out.setValue(x, y, z, static_cast<double>((sum + 4) >> 3));
            }
    return out;
}

double brickVoxel(const std::vector<std::byte>& brick, ScalarType type, int i, int j, int k) {
    const std::size_t at = (static_cast<std::size_t>(k) * BRICK + j) * BRICK + i;
    if (type == ScalarType::UInt8) return static_cast<double>(std::to_integer<int>(brick[at]));
    std::uint16_t v;
    std::memcpy(&v, brick.data() + at * 2, 2);
    return type == ScalarType::Int16 ? static_cast<std::int16_t>(v) : v;
}

// Every brick of every level holds its level's voxels at clamped
// coordinates (aprons included), and its recorded min/max.
void expectBricksMatch(const PyramidFile& file, const Volume& level0) {
    const PyramidGeometry& g = file.geometry();
    Volume level = level0;
    std::vector<std::byte> brick(g.brickBytes());
    for (std::size_t l = 0; l < g.levels.size(); ++l) {
        ASSERT_EQ(level.dims, g.levels[l].dims) << "level " << l;
        const glm::ivec3 bricks = g.levels[l].bricks;
        for (int bz = 0; bz < bricks.z; ++bz)
            for (int by = 0; by < bricks.y; ++by)
                for (int bx = 0; bx < bricks.x; ++bx) {
                    const std::uint64_t index = g.brickIndex(static_cast<int>(l), {bx, by, bz});
                    ASSERT_TRUE(file.readBrick(index, brick));
                    const glm::ivec3 o = g.brickOrigin({bx, by, bz});
                    double lo = 1e9, hi = -1e9;
                    int mismatches = 0;
                    for (int k = 0; k < BRICK; ++k)
                        for (int j = 0; j < BRICK; ++j)
                            for (int i = 0; i < BRICK; ++i) {
                                const glm::ivec3 p = glm::clamp(o + glm::ivec3(i, j, k),
                                                                glm::ivec3(0), level.dims - 1);
                                const double want = level.valueAt(p.x, p.y, p.z);
                                const double got = brickVoxel(brick, g.type, i, j, k);
                                mismatches += want != got;
                                lo = std::min(lo, got);
                                hi = std::max(hi, got);
                            }
                    EXPECT_EQ(mismatches, 0)
                        << "level " << l << " brick " << bx << "," << by << "," << bz;
                    EXPECT_EQ(file.record(index).min, lo);
                    EXPECT_EQ(file.record(index).max, hi);
                }
        level = halve(level);
    }
}

struct Built {
    test::TempDir dir;
    std::filesystem::path source;
    std::filesystem::path pyramid;
};

void buildSmall(Built& b, ScalarType type = ScalarType::UInt16) {
    b.source = b.dir / "small.nrrd";
    b.pyramid = b.dir / "small.obpyr";
    ASSERT_TRUE(writeSyntheticVolume(smallSpec(type), b.source, VolumeFileFormat::Nrrd));
    auto mapped = MappedVolumeFile::open(b.source);
    ASSERT_TRUE(mapped) << mapped.message();
    auto stats = buildPyramid(*mapped, b.pyramid, smallOptions());
    ASSERT_TRUE(stats) << stats.message();
}

TEST(PyramidGeometry, HalvesUntilOneBrick) {
    auto g = PyramidGeometry::make({1024, 1024, 768}, ScalarType::UInt16, 64, 1);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->interior(), 62);
    EXPECT_EQ(g->levels[0].bricks, glm::ivec3(17, 17, 13));
    EXPECT_EQ(g->levels[1].dims, glm::ivec3(512, 512, 384));
    EXPECT_EQ(g->levels.back().bricks, glm::ivec3(1));
    EXPECT_EQ(g->levels.size(), 6u);  // 1024, 512, 256, 128, 64, 32
    EXPECT_EQ(g->brickIndex(1, {0, 0, 0}), 17u * 17u * 13u);
    EXPECT_FALSE(PyramidGeometry::make({0, 4, 4}, ScalarType::UInt8));
    EXPECT_FALSE(PyramidGeometry::make({4, 4, 4}, ScalarType::Float32));
    EXPECT_FALSE(PyramidGeometry::make({4, 4, 4}, ScalarType::UInt8, 63, 1));  // odd interior
}

TEST(SyntheticVolume, NrrdLoadsWithTheProjectLoaderAsGenerated) {
    test::TempDir dir;
    const SyntheticVolumeSpec spec = smallSpec();
    ASSERT_TRUE(writeSyntheticVolume(spec, dir / "v.nrrd", VolumeFileFormat::Nrrd));
    auto loaded = loadVolume(dir / "v.nrrd");
    ASSERT_TRUE(loaded) << loaded.message();
    const Volume reference = syntheticVolume(spec);
    EXPECT_EQ(loaded->dims, spec.dims);
    EXPECT_EQ(loaded->voxels, reference.voxels);
    // Structure, not a constant: shells, an empty outside and noise.
    const ValueRange range = reference.valueRange();
    EXPECT_EQ(range.min, 0.0);
    EXPECT_GT(range.max, 3000.0);
    EXPECT_EQ(syntheticVolume(spec).voxels, reference.voxels);  // deterministic
}

TEST(Pyramid, BricksAndApronsMatchTheSourceAtEveryLevel) {
    for (ScalarType type : {ScalarType::UInt16, ScalarType::UInt8}) {
        Built b;
        buildSmall(b, type);
        auto file = PyramidFile::open(b.pyramid, /*verifyBricks=*/true);
        ASSERT_TRUE(file) << file.message();
        expectBricksMatch(*file, syntheticVolume(smallSpec(type)));
    }
}

TEST(Pyramid, SignedSixteenBitStaysInItsUnits) {
    // CT in Hounsfield units: negative values survive every level unchanged
    // in type (no quantisation to 8 bits, no offset).
    test::TempDir dir;
    Volume ct({37, 29, 23}, ScalarType::Int16);
    for (int z = 0; z < ct.dims.z; ++z)
        for (int y = 0; y < ct.dims.y; ++y)
            for (int x = 0; x < ct.dims.x; ++x)
                ct.setValue(x, y, z, ((x * 37 + y * 11 + z * 53) % 2400) - 1024);
    const auto raw = dir / "ct_37x29x23_int16.raw";
    test::writeBytes(raw, ct.voxels.data(), ct.voxels.size());
    auto mapped = MappedVolumeFile::open(raw);
    ASSERT_TRUE(mapped) << mapped.message();
    ASSERT_TRUE(buildPyramid(*mapped, dir / "ct.obpyr", smallOptions()));
    auto file = PyramidFile::open(dir / "ct.obpyr", true);
    ASSERT_TRUE(file) << file.message();
    EXPECT_EQ(file->geometry().type, ScalarType::Int16);
    EXPECT_EQ(file->record(0).min, -1024);
    expectBricksMatch(*file, ct);
}

TEST(PyramidCache, AStaleCacheIsRebuiltWithoutCallingItDamaged) {
    Built b;
    buildSmall(b);
    // The source changes (a new mtime): the cache no longer describes it.
    std::filesystem::last_write_time(
        b.source, std::filesystem::last_write_time(b.source) + std::chrono::seconds(5));
    auto reopened = openOrBuildPyramid(b.source, b.pyramid, smallOptions());
    ASSERT_TRUE(reopened) << reopened.message();
    EXPECT_TRUE(reopened->rebuilt);
    EXPECT_NE(reopened->warning.find("another version"), std::string::npos) << reopened->warning;
    auto again = openOrBuildPyramid(b.source, b.pyramid, smallOptions());
    ASSERT_TRUE(again);
    EXPECT_FALSE(again->rebuilt);
}

TEST(PyramidCache, AVolumeInMemoryBuildsTheSamePyramidAndIsKnownByItsFingerprint) {
    // A retrieved PACS series is bricked from memory (MappedVolumeFile::view).
    test::TempDir dir;
    const Volume volume = syntheticVolume(smallSpec());
    const std::vector<std::byte> before = volume.voxels;
    auto view = MappedVolumeFile::view(volume, 42);
    ASSERT_TRUE(view) << view.message();
    auto built = openOrBuildPyramid(*view, "series", dir / "mem.obpyr", smallOptions());
    ASSERT_TRUE(built) << built.message();
    EXPECT_TRUE(built->rebuilt);
    EXPECT_EQ(built->file.header().sourceFingerprint, 42u);
    expectBricksMatch(built->file, volume);
    // The converter drops the slices it has read from a file's mapping;
    // anonymous memory would read back as zeros: a view keeps them.
    EXPECT_EQ(volume.voxels, before);
    auto again = openOrBuildPyramid(*view, "series", dir / "mem.obpyr", smallOptions());
    ASSERT_TRUE(again);
    EXPECT_FALSE(again->rebuilt);
    auto other = MappedVolumeFile::view(volume, 43);
    ASSERT_TRUE(other);
    auto changed = openOrBuildPyramid(*other, "series", dir / "mem.obpyr", smallOptions());
    ASSERT_TRUE(changed);
    EXPECT_TRUE(changed->rebuilt);
    EXPECT_NE(changed->warning.find("another version of series"), std::string::npos);
    // What the pyramid cannot hold, or voxels that do not fill the dims.
    EXPECT_FALSE(MappedVolumeFile::view(Volume({4, 4, 4}, ScalarType::Float32), 1));
    Volume shortVolume({4, 4, 4}, ScalarType::UInt16);
    shortVolume.voxels.resize(10);
    EXPECT_FALSE(MappedVolumeFile::view(shortVolume, 1));
}

TEST(Pyramid, EmptyBricksAreStoredAsConstants) {
    Built b;
    buildSmall(b);
    auto file = PyramidFile::open(b.pyramid);
    ASSERT_TRUE(file);
    int constant = 0;
    for (std::uint64_t i = 0; i < file->geometry().brickCount(); ++i)
        constant += (file->record(i).flags & BRICK_CONSTANT) != 0;
    EXPECT_GT(constant, 0);  // the corners outside the outer shell
}

TEST(Pyramid, ReportsProgressAndStopsWhenCancelled) {
    test::TempDir dir;
    ASSERT_TRUE(writeSyntheticVolume(smallSpec(), dir / "v.nrrd", VolumeFileFormat::Nrrd));
    auto mapped = MappedVolumeFile::open(dir / "v.nrrd");
    ASSERT_TRUE(mapped);
    std::vector<double> seen;
    PyramidBuildOptions options = smallOptions();
    options.progress = [&](double f) { seen.push_back(f); };
    ASSERT_TRUE(buildPyramid(*mapped, dir / "a.obpyr", options));
    ASSERT_FALSE(seen.empty());
    EXPECT_TRUE(std::is_sorted(seen.begin(), seen.end()));
    EXPECT_NEAR(seen.back(), 1.0, 1e-9);

    CancelToken cancel;
    options.cancel = &cancel;
    options.progress = [&](double f) {
        if (f > 0.3) cancel.cancel();
    };
    auto cancelled = buildPyramid(*mapped, dir / "b.obpyr", options);
    EXPECT_FALSE(cancelled);
    // Nothing left behind: no output, no partial file, no level files.
    for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
        EXPECT_TRUE(entry.path().filename() == "v.nrrd" || entry.path().filename() == "a.obpyr")
            << entry.path();
}

void corrupt(const std::filesystem::path& path, std::uint64_t offset) {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(static_cast<std::streamoff>(offset));
    char c = 0;
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x5a);
    f.seekp(static_cast<std::streamoff>(offset));
    f.write(&c, 1);
}

TEST(PyramidCache, DamagedFilesAreRebuiltWithAWarning) {
    Built b;
    buildSmall(b);
    const auto size = std::filesystem::file_size(b.pyramid);
    auto intact = PyramidFile::open(b.pyramid);
    ASSERT_TRUE(intact);
    std::uint64_t dataBrick = 0;
    while (intact->record(dataBrick).flags & BRICK_CONSTANT) ++dataBrick;
    const std::uint64_t frameByte = intact->record(dataBrick).offset + 5;

    // Each damage is detected, rebuilt with a warning, and the result intact.
    const std::vector<std::pair<const char*, std::function<void()>>> damages = {
        {"truncated", [&] { std::filesystem::resize_file(b.pyramid, size - 7); }},
        {"header", [&] { corrupt(b.pyramid, 20); }},
        {"index", [&] { corrupt(b.pyramid, size - 10); }},
        {"brick", [&] { corrupt(b.pyramid, frameByte); }},
        {"appended", [&] { std::ofstream(b.pyramid, std::ios::app) << "x"; }},
    };
    for (const auto& [what, damage] : damages) {
        damage();
        EXPECT_FALSE(PyramidFile::open(b.pyramid, /*verifyBricks=*/true)) << what;
        auto reopened = openOrBuildPyramid(b.source, b.pyramid, smallOptions());
        ASSERT_TRUE(reopened) << what << ": " << reopened.message();
        EXPECT_TRUE(reopened->rebuilt) << what;
        EXPECT_NE(reopened->warning.find("damaged"), std::string::npos) << what;
        EXPECT_TRUE(PyramidFile::open(b.pyramid, true)) << what;
        EXPECT_EQ(std::filesystem::file_size(b.pyramid), size) << what;
    }
    // An intact cache of the same source is opened, not rebuilt.
    auto again = openOrBuildPyramid(b.source, b.pyramid, smallOptions());
    ASSERT_TRUE(again);
    EXPECT_FALSE(again->rebuilt);
    EXPECT_TRUE(again->warning.empty());
}

TEST(PyramidFile, HostileSizesAreRefusedBeforeAllocating) {
    test::TempDir dir;
    // A well-formed header (checksum right) claiming a 2^20 cube: its brick
    // count (~4.8e12 records) would need 150 TB of index.
    PyramidHeader h;
    h.geometry = *PyramidGeometry::make({1 << 20, 1 << 20, 1 << 20}, ScalarType::UInt16);
    h.brickCount = h.geometry.brickCount();
    h.indexOffset = PYRAMID_HEADER_BYTES;
    const auto bytes = encodeHeader(h);
    test::writeBytes(dir / "huge.obpyr", bytes.data(), bytes.size());
    auto opened = PyramidFile::open(dir / "huge.obpyr");
    ASSERT_FALSE(opened);
    EXPECT_NE(opened.message().find("size"), std::string::npos) << opened.message();
    // A brick count the size does not give.
    h.geometry = *PyramidGeometry::make({8, 8, 8}, ScalarType::UInt8);
    h.brickCount = 1000;
    const auto lying = encodeHeader(h);
    EXPECT_FALSE(decodeHeader(lying));
    EXPECT_FALSE(PyramidFile::open(dir / "missing.obpyr"));
}

TEST(MappedVolumeFile, RefusesLayoutsLargerThanTheFile) {
    test::TempDir dir;
    const std::string header = nrrdHeader({64, 64, 64}, ScalarType::UInt16);
    test::writeBytes(dir / "short.nrrd", header.data(), header.size());
    EXPECT_FALSE(MappedVolumeFile::open(dir / "short.nrrd"));
    const std::string gz = "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\n";
    test::writeBytes(dir / "gz.nrrd", gz.data(), gz.size());
    EXPECT_FALSE(MappedVolumeFile::open(dir / "gz.nrrd"));
    std::vector<std::uint8_t> raw(2 * 3 * 4, 9);
    test::writeBytes(dir / "v_2x3x4_uint8.raw", raw);
    auto ok = MappedVolumeFile::open(dir / "v_2x3x4_uint8.raw");
    ASSERT_TRUE(ok) << ok.message();
    EXPECT_EQ(ok->dims(), glm::ivec3(2, 3, 4));
    EXPECT_FALSE(MappedVolumeFile::open(dir / "v_2x3x5_uint8.raw"));  // missing file
    test::writeBytes(dir / "w_2x3x5_uint8.raw", raw);                 // one slice short
    EXPECT_FALSE(MappedVolumeFile::open(dir / "w_2x3x5_uint8.raw"));
}

TEST(BrickCache, ServesBricksLeastRecentlyUsedUnderItsBudget) {
    Built b;
    buildSmall(b);
    auto file = std::make_shared<PyramidFile>(*PyramidFile::open(b.pyramid));
    const std::size_t brickBytes = file->geometry().brickBytes();
    BrickCache cache(file, 3 * brickBytes);
    std::vector<std::byte> direct(brickBytes);
    for (int x = 0; x < 4; ++x) {
        auto brick = cache.brick(0, {x, 1, 1});
        ASSERT_TRUE(brick) << brick.message();
        ASSERT_TRUE(file->readBrick(file->geometry().brickIndex(0, {x, 1, 1}), direct));
        EXPECT_EQ(**brick, direct);
    }
    EXPECT_EQ(cache.misses(), 4u);
    EXPECT_EQ(cache.evictions(), 1u);
    EXPECT_LE(cache.residentBytes(), 3 * brickBytes);
    ASSERT_TRUE(cache.brick(0, {3, 1, 1}));  // most recent: a hit
    EXPECT_EQ(cache.hits(), 1u);
    ASSERT_TRUE(cache.brick(0, {0, 1, 1}));  // the first, evicted: a miss
    EXPECT_EQ(cache.misses(), 5u);
    const int levels = static_cast<int>(file->geometry().levels.size());
    ASSERT_TRUE(cache.brick(levels - 1, {0, 0, 0}));
    EXPECT_FALSE(cache.brick(levels, {0, 0, 0}));
    EXPECT_FALSE(cache.brick(0, {-1, 0, 0}));
    EXPECT_FALSE(cache.brick(0, {1000, 0, 0}));
}

}  // namespace
}  // namespace obscura
