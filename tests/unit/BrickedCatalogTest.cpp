// Data files above the bricking threshold open bricked (docs/large-volumes.md):
// the catalog builds their pyramid, hands out a proxy volume and reports
// the dataset's real size; files below it load whole as before.
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "obscura/render/BrickedVolume.h"
#include "obscura/session/DatasetCatalog.h"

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

}  // namespace
}  // namespace obscura
