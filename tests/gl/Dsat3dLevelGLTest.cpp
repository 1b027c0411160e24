// dsat3d's table at a level (server/render/sat/SatLevel.h, issue 17): a
// coarse table is scanned from each cell's mean value, `auto` takes the
// finest table within a quarter of the GPU budget, and a half-resolution
// table keeps the image.
#include <vector>

#include <gtest/gtest.h>

#include "GlTestSupport.h"
#include "obscura/volume/DemoVolumes.h"
#include "render/VolumeTexture.h"
#include "render/sat/SatLevel.h"

namespace obscura {
namespace {

using test::compareFrames;
using test::makeScene;
using test::renderOk;
using test::setParameter;
using test::sharedRenderer;
using test::statOf;

std::vector<std::uint16_t> readR16(const VolumeTexture& texture) {
    const glm::ivec3 d = texture.dims();
    std::vector<std::uint16_t> texels(static_cast<std::size_t>(d.x) * d.y * d.z);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(texture.texture().id(), 0, GL_RED, GL_UNSIGNED_SHORT,
                      static_cast<GLsizei>(texels.size() * 2), texels.data());
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    return texels;
}

// 5 x 4 x 3 voxels in cells of 2: 3 x 2 x 2 cells, the last along x and z
// holding fewer voxels. Each cell is the mean of the mapped values of the
// voxels it holds, not the map of their mean.
TEST(Dsat3dLevelGLTest, ACoarseSourceHoldsEachCellsMeanValue) {
    Volume volume({5, 4, 3}, ScalarType::UInt8);
    for (int z = 0; z < 3; ++z)
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 5; ++x) volume.setValue(x, y, z, x + 10 * y + 50 * z);
    auto scalar = VolumeTexture::create(volume);
    ASSERT_TRUE(scalar);
    const auto expect = [&](const std::vector<std::uint32_t>& values) {
        std::vector<std::uint16_t> cells;
        for (int cz = 0; cz < 2; ++cz)
            for (int cy = 0; cy < 2; ++cy)
                for (int cx = 0; cx < 3; ++cx) {
                    std::uint64_t sum = 0, count = 0;
                    for (int z = 2 * cz; z < std::min(3, 2 * cz + 2); ++z)
                        for (int y = 2 * cy; y < 2 * cy + 2; ++y)
                            for (int x = 2 * cx; x < std::min(5, 2 * cx + 2); ++x, ++count)
                                sum += values[static_cast<std::size_t>(volume.valueAt(x, y, z))];
                    cells.push_back(static_cast<std::uint16_t>((sum + count / 2) / count));
                }
        return cells;
    };
    const std::vector<std::uint32_t> density = densityValuesOf(**scalar);
    EXPECT_EQ(density[255], 65535u);
    const std::vector<std::uint32_t> step = [] {
        std::vector<std::uint32_t> values(256, 0);
        for (std::size_t q = 60; q < 256; ++q) values[q] = 65535;
        return values;
    }();
    for (const auto* values : {&density, &step}) {
        auto coarse = coarseSatSource(volume, **scalar, 2, *values);
        ASSERT_TRUE(coarse) << coarse.message();
        EXPECT_EQ((*coarse)->dims(), glm::ivec3(3, 2, 2));
        EXPECT_EQ((*coarse)->valueScale(), (*scalar)->valueScale());
        EXPECT_EQ((*coarse)->valueBias(), (*scalar)->valueBias());
        EXPECT_EQ(readR16(**coarse), expect(*values));
    }
    // The cell of voxels 0..1 x 0..1 x 0..1 has values 0..61: under the
    // step map 2 of its 8 are opaque (60, 61), a quarter, where its mean
    // value (30.5) would be transparent.
    EXPECT_EQ(expect(step)[0], 16384);
    EXPECT_FALSE(coarseSatSource(volume, **scalar, 3, density));
    EXPECT_FALSE(coarseSatSource(volume, **scalar, 2, std::vector<std::uint32_t>(255)));
    EXPECT_FALSE(coarseSatSource(volume, **scalar, 2, std::vector<std::uint32_t>(256, 65536)));
}

TEST(Dsat3dLevelGLTest, TheFactorIsTheFinestWithinAQuarterOfTheBudget) {
    constexpr std::size_t MB = std::size_t{1} << 20;
    EXPECT_EQ(satTableFactor({256, 256, 256}, 1024 * MB), 1);     // 64 MiB
    EXPECT_EQ(satTableFactor({512, 512, 512}, 1024 * MB), 2);     // 512 MiB, then 64
    EXPECT_EQ(satTableFactor({1024, 1024, 768}, 2048 * MB), 2);   // 3 GiB, then 384 MiB
    EXPECT_EQ(satTableFactor({2048, 2048, 2048}, 2048 * MB), 4);  // the coarsest
    EXPECT_EQ(satTableDims({5, 4, 3}, 2), glm::ivec3(3, 2, 2));
    EXPECT_EQ(satTableBytes({5, 4, 3}, 2), std::size_t{12} * 4);
}

// The image changes little at half resolution: the octants span r voxels
// either way, their faces following the shaded point (measured: mean 0.19
// and 0.21 of 255, max 4 and 6, opacity and density tables; 0.43 and 0.40
// with faces snapped to the 2-voxel lattice).
constexpr double HALF_MEAN_ABS = 0.5;

TEST(Dsat3dLevelGLTest, AutoBuildsTheTableThatFitsTheBudget) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(48)), "generic", "dsat3d");
    StructureCache& cache = sharedRenderer().cache();
    const Frame full = renderOk(scene);
    EXPECT_EQ(statOf(full, "satTableFactor"), 1.0);
    const std::size_t budget = cache.budgetBytes();
    cache.setBudgetBytes(std::size_t{1} << 20);  // a quarter: 256 KiB < 48^3 x 4 B = 432 KiB
    const Frame tight = renderOk(scene);
    cache.setBudgetBytes(budget);
    EXPECT_EQ(statOf(tight, "satTableFactor"), 2.0);
    bool reported = false;
    for (const StructureUse& use : tight.structures)
        if (use.key.find("dsat3d-opacity-sat") != std::string::npos) {
            reported = true;
            EXPECT_NE(use.key.find("factor=2"), std::string::npos);
            EXPECT_EQ(use.bytes, std::size_t{24} * 24 * 24 * 4);
        }
    EXPECT_TRUE(reported);
    const auto d = compareFrames(tight, full, 8);
    EXPECT_LE(d.meanAbs, HALF_MEAN_ABS);
    EXPECT_GT(d.meanAbs, 0.0);  // a coarser table, not the full one again

    // The density table (the paper's) at half resolution too.
    setParameter(scene, "table=density");
    setParameter(scene, "tableResolution=half");
    const Frame densityHalf = renderOk(scene);
    setParameter(scene, "tableResolution=full");
    const Frame densityFull = renderOk(scene);
    EXPECT_EQ(statOf(densityHalf, "satTableFactor"), 2.0);
    const auto dd = compareFrames(densityHalf, densityFull, 8);
    EXPECT_LE(dd.meanAbs, HALF_MEAN_ABS);
}

// A coarse table's octant faces follow the shaded point on every axis
// (octantFaces=continuous, the default, is continuous-all there): snapped
// to its lattice they would step every 2 or 4 voxels.
TEST(Dsat3dLevelGLTest, ACoarseTablesOctantFacesAreContinuousOnEveryAxis) {
    Scene scene =
        makeScene(std::make_shared<const Volume>(makeSheppLoganPhantom(48)), "generic", "dsat3d");
    setParameter(scene, "tableResolution=quarter");
    const Frame byDefault = renderOk(scene);
    setParameter(scene, "octantFaces=continuous-all");
    const Frame everyAxis = renderOk(scene);
    setParameter(scene, "octantFaces=voxel");
    const Frame snapped = renderOk(scene);
    EXPECT_EQ(compareFrames(byDefault, everyAxis, 8).maxAbs, 0);
    EXPECT_GT(compareFrames(byDefault, snapped, 8).meanAbs, 0.1);
}

}  // namespace
}  // namespace obscura
