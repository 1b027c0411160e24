// Data files above the bricking threshold open bricked (docs/large-volumes.md):
// the catalog builds their pyramid, hands out a proxy volume and reports
// the dataset's real size; files below it load whole as before.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "obscura/render/BrickedVolume.h"
#include "obscura/session/DatasetCatalog.h"
#include "obscura/volume/VolumeGeometry.h"

namespace obscura {
namespace {

class BrickedCatalogTest : public ::testing::Test {
  protected:
    void SetUp() override {
        dir = std::filesystem::temp_directory_path() /
              ("obscura-bricked-catalog-" + std::to_string(::getpid()));
        std::filesystem::create_directories(dir / "data");
        // 130x70x40 uint8: 364 000 bytes, 3x2x1 bricks at level 0.
        std::ofstream out(dir / "data" / "ramp_130x70x40_uint8.raw", std::ios::binary);
        for (int i = 0; i < 130 * 70 * 40; ++i) out.put(static_cast<char>(i % 130));
    }
    void TearDown() override { std::filesystem::remove_all(dir); }

    BrickingOptions bricking(std::uint64_t threshold) const {
        BrickingOptions o;
        o.thresholdBytes = threshold;
        o.cacheDir = dir / "pyramids";
        o.proxyBytes = 100000;  // level 1 (65x35x20) fits, level 0 does not
        return o;
    }

    std::filesystem::path dir;
};

TEST_F(BrickedCatalogTest, LargeFilesOpenBrickedWithAProxy) {
    DatasetCatalog catalog(dir / "data", dir / "uploads");
    catalog.setBricking(bricking(100000));
    auto loaded = catalog.open("ramp_130x70x40_uint8.raw");
    ASSERT_TRUE(loaded) << loaded.message();
    ASSERT_TRUE(loaded->bricked);
    EXPECT_EQ(loaded->bricked->proxyLevel(), 1);
    EXPECT_EQ(loaded->volume->dims, glm::ivec3(65, 35, 20));
    EXPECT_EQ(loaded->info.dims, (std::array<std::uint32_t, 3>{130, 70, 40}));
    EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "pyramids"),
                            std::filesystem::directory_iterator{}),
              1);
}

TEST_F(BrickedCatalogTest, SmallFilesAndDisabledBrickingLoadWhole) {
    for (std::uint64_t threshold : {std::uint64_t{0}, std::uint64_t{1} << 20}) {
        DatasetCatalog catalog(dir / "data", dir / "uploads");
        catalog.setBricking(bricking(threshold));
        auto loaded = catalog.open("ramp_130x70x40_uint8.raw");
        ASSERT_TRUE(loaded) << loaded.message();
        EXPECT_FALSE(loaded->bricked) << threshold;
        EXPECT_EQ(loaded->volume->dims, glm::ivec3(130, 70, 40));
    }
}

// 130x70x40 uint16 (728 000 bytes), anisotropic and oblique, in RAS (the
// loader flips it to LPS), with an origin.
void writeAnisotropicNrrd(const std::filesystem::path& path) {
    std::ofstream out(path, std::ios::binary);
    out << "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 130 70 40\nencoding: raw\n"
           "endian: little\nspace: right-anterior-superior\n"
           "space directions: (0.5,0,0) (0,0.6,0.8) (0,-2,1.5)\n"
           "space origin: (10,-20,30)\n\n";
    for (int z = 0; z < 40; ++z)
        for (int y = 0; y < 70; ++y)
            for (int x = 0; x < 130; ++x) {
                const auto v = static_cast<std::uint16_t>(100 + 7 * x + 3 * y + 11 * z);
                out.put(static_cast<char>(v & 0xff)).put(static_cast<char>(v >> 8));
            }
}

TEST_F(BrickedCatalogTest, ABrickedNrrdKeepsItsHeadersGeometry) {
    writeAnisotropicNrrd(dir / "data" / "oblique.nrrd");
    DatasetCatalog whole(dir / "data", dir / "uploads");
    DatasetCatalog bricked(dir / "data", dir / "uploads");
    auto options = bricking(100000);
    options.proxyBytes = 200000;  // level 1 (65x35x20 uint16, 182 000 bytes)
    bricked.setBricking(options);
    auto a = whole.open("oblique.nrrd");
    auto b = bricked.open("oblique.nrrd");
    ASSERT_TRUE(a && b) << a.message() << b.message();
    ASSERT_FALSE(a->bricked);
    ASSERT_TRUE(b->bricked);
    EXPECT_EQ(b->bricked->proxyLevel(), 1);
    // The dataset as clients see it.
    EXPECT_EQ(b->info.dims, a->info.dims);
    for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(b->info.spacing[static_cast<std::size_t>(i)],
                    a->info.spacing[static_cast<std::size_t>(i)], 1e-12);
    EXPECT_NEAR(a->info.spacing[2], 2.5, 1e-12);
    EXPECT_EQ(b->info.name, a->info.name);
    EXPECT_EQ(b->info.modality, a->info.modality);
    // The pyramid stores level 0's spacing.
    EXPECT_EQ(b->bricked->spacing(), a->volume->spacing);
    // The proxy covers the same box in patient space.
    auto ga = VolumeGeometry::of(*a->volume);
    auto gb = VolumeGeometry::of(*b->volume);
    ASSERT_TRUE(ga && gb);
    const auto ca = ga->corners();
    const auto cb = gb->corners();
    for (std::size_t i = 0; i < ca.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(cb[i][c], ca[i][c], 1e-9) << i << " " << c;
    EXPECT_NEAR(glm::length(gb->centre() - ga->centre()), 0.0, 1e-9);
}

// A volume in memory (a retrieved PACS series) opens bricked above the
// threshold as a file does: the same box in patient space, its value range,
// a pyramid found again by its content; below it, or in a type the pyramid
// cannot hold, it loads whole (nullopt).
TEST_F(BrickedCatalogTest, AVolumeInMemoryOpensBrickedAboveTheThreshold) {
    writeAnisotropicNrrd(dir / "data" / "oblique.nrrd");
    DatasetCatalog whole(dir / "data", dir / "uploads");
    auto a = whole.open("oblique.nrrd");
    ASSERT_TRUE(a) << a.message();
    Volume series = *a->volume;
    series.name = "pacs:node CT series";
    DatasetCatalog catalog(dir / "data", dir / "uploads");
    auto options = bricking(100000);
    options.proxyBytes = 200000;  // level 1
    catalog.setBricking(options);
    std::vector<std::string> stages;
    DatasetCatalog::BuildHooks hooks;
    hooks.progress = [&](double, const std::string& stage) { stages.push_back(stage); };
    auto b = catalog.openInMemoryBricked("pacs:node:1.2.3", series, "series-dir", &hooks);
    ASSERT_TRUE(b && *b) << (b ? b->message() : "nullopt");
    const LoadedDataset& d = **b;
    ASSERT_TRUE(d.bricked);
    EXPECT_EQ(d.bricked->proxyLevel(), 1);
    EXPECT_EQ(d.info.dims, a->info.dims);
    EXPECT_EQ(d.info.name, series.name);
    EXPECT_EQ(d.bricked->spacing(), series.spacing);
    EXPECT_NE(std::find_if(stages.begin(), stages.end(),
                           [](const std::string& s) { return s.find("of 0.7 MB") != s.npos; }),
              stages.end());
    auto ga = VolumeGeometry::of(series);
    auto gb = VolumeGeometry::of(*d.volume);
    ASSERT_TRUE(ga && gb);
    const auto ca = ga->corners();
    const auto cb = gb->corners();
    for (std::size_t i = 0; i < ca.size(); ++i)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(cb[i][c], ca[i][c], 1e-9) << i << " " << c;
    // The same voxels again: the cached pyramid, no build.
    stages.clear();
    auto again = catalog.openInMemoryBricked("pacs:node:1.2.3", series, "series-dir", &hooks);
    ASSERT_TRUE(again && *again);
    EXPECT_EQ(std::count_if(stages.begin(), stages.end(),
                            [](const std::string& s) { return s.starts_with("building"); }),
              0);
    EXPECT_EQ((*again)->volumeId, d.volumeId);

    DatasetCatalog high(dir / "data", dir / "uploads");
    high.setBricking(bricking(1 << 20));
    EXPECT_FALSE(high.openInMemoryBricked("x", series, "k", nullptr).has_value());
    Volume floats({130, 70, 40}, ScalarType::Float32);
    EXPECT_FALSE(catalog.openInMemoryBricked("x", floats, "k", nullptr).has_value());
}

TEST_F(BrickedCatalogTest, AListingDescribesLargeFilesWithoutBuildingTheirPyramid) {
    DatasetCatalog catalog(dir / "data", dir / "uploads");
    catalog.setBricking(bricking(100000));
    bool listed = false;
    for (const auto& d : catalog.list())
        if (d.id == "ramp_130x70x40_uint8.raw") {
            listed = true;
            EXPECT_EQ(d.dims, (std::array<std::uint32_t, 3>{130, 70, 40}));
            EXPECT_EQ(d.voxelType, "uint8");
        }
    EXPECT_TRUE(listed);
    EXPECT_FALSE(std::filesystem::exists(dir / "pyramids") &&
                 !std::filesystem::is_empty(dir / "pyramids"));
}

TEST_F(BrickedCatalogTest, TwoOwnersOpeningInTheBackgroundShareOneJob) {
    DatasetCatalog catalog(dir / "data", dir / "uploads");
    catalog.setBricking(bricking(100000));
    std::vector<double> heard;
    std::mutex heardMutex;
    auto a = catalog.openInBackground("ramp_130x70x40_uint8.raw", "", 1,
                                      [&](std::uint32_t, double f, const std::string&) {
                                          std::lock_guard lock(heardMutex);
                                          heard.push_back(f);
                                      });
    auto b = catalog.openInBackground("ramp_130x70x40_uint8.raw", "", 2);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE(*a && *b) << a->message() << b->message();
    EXPECT_EQ(**a, **b);
    ASSERT_TRUE(catalog.pyramidJobs().waitFinished(**a, std::chrono::seconds(60)));
    EXPECT_EQ(catalog.pyramidJobs().status(**a)->state, JobStatus::State::Done);
    // The steps in order up to 1, then (from the job's worker, just after
    // the job's end) that it has finished, so a session need not poll.
    const auto lastHeard = [&] {
        std::lock_guard lock(heardMutex);
        return heard.empty() ? 0.0 : heard.back();
    };
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (lastHeard() != DatasetCatalog::PYRAMID_JOB_FINISHED &&
           std::chrono::steady_clock::now() < deadline)
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    {
        std::lock_guard lock(heardMutex);
        ASSERT_GE(heard.size(), 2u);
        EXPECT_EQ(heard.back(), DatasetCatalog::PYRAMID_JOB_FINISHED);
        EXPECT_TRUE(std::is_sorted(heard.begin(), heard.end() - 1));
        EXPECT_DOUBLE_EQ(heard[heard.size() - 2], 1.0);
    }
    // Loaded now: open() returns it, and no second job starts.
    EXPECT_FALSE(catalog.openInBackground("ramp_130x70x40_uint8.raw", "", 3));
    auto loaded = catalog.open("ramp_130x70x40_uint8.raw");
    ASSERT_TRUE(loaded) << loaded.message();
    EXPECT_TRUE(loaded->bricked);
    // Small files and demos never go to the background.
    EXPECT_FALSE(catalog.openInBackground("demo:phantom", "", 1));
}

}  // namespace
}  // namespace obscura
