// The first-view CT demo (demo:chest-ct): Hounsfield values where its
// tissues are, geometry of an axial LPS series, determinism; and the preset
// library the server's first view draws on (TfPresetLibrary.h).
#include "obscura/volume/ChestCtPhantom.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "obscura/render/TfPresetLibrary.h"
#include "obscura/volume/DemoVolumes.h"

namespace obscura {
namespace {

using V = ChestCtValues;

// The voxel nearest a point in the phantom's frame (mm: left, up, front).
double huAt(const Volume& v, double left, double up, double front) {
    const double h = v.spacing.x;
    const int x = static_cast<int>(std::lround(left / h + 0.5 * v.dims.x - 0.5));
    const int y = static_cast<int>(std::lround(0.5 * v.dims.y - 0.5 - front / h));
    const int z = static_cast<int>(std::lround(up / h + 0.5 * v.dims.z - 0.5));
    return v.valueAt(x, y, z);
}

TEST(ChestCtPhantom, IsAnAxialCtSeriesInHounsfieldUnits) {
    auto v = makeDemoVolume("demo:chest-ct");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(128, 90, 128));
    EXPECT_EQ(v->type, ScalarType::Int16);
    EXPECT_EQ(v->modality, "CT");
    EXPECT_DOUBLE_EQ(v->spacing.x, 340.0 / 128.0);
    EXPECT_EQ(v->spacing.x, v->spacing.z);
    const ValueRange range = v->valueRange();
    EXPECT_EQ(range.min, V::AIR);
    EXPECT_GT(range.max, 900.0) << "cortical bone";
    EXPECT_LE(range.max, V::CORTICAL_BONE);
}

TEST(ChestCtPhantom, TissuesHaveTheirValues) {
    const Volume v = makeChestCtPhantom(128);
    EXPECT_EQ(v.valueAt(0, 0, 0), V::AIR);
    EXPECT_EQ(huAt(v, 0.0, 0.0, 112.0), V::AIR) << "in front of the body";
    EXPECT_EQ(huAt(v, 0.0, 0.0, 100.0), V::FAT) << "under the skin at the front";
    EXPECT_EQ(huAt(v, 72.0, 25.0, -5.0), V::LUNG) << "the patient's left lung";
    EXPECT_EQ(huAt(v, -72.0, 25.0, -5.0), V::LUNG) << "the right lung";
    EXPECT_EQ(huAt(v, 18.0, -30.0, 28.0), V::BLOOD) << "the heart, on the left";
    EXPECT_EQ(huAt(v, 25.0, 60.0, -45.0), V::CONTRAST_BLOOD) << "the descending aorta";
    EXPECT_EQ(huAt(v, 0.0, 0.0, -72.0), V::CANCELLOUS_BONE) << "a vertebral body";
    EXPECT_EQ(huAt(v, 0.0, 14.0, -72.0), V::DISC) << "the disc above it";
    EXPECT_EQ(huAt(v, 0.0, 0.0, -100.0), V::CSF) << "the spinal canal";
}

TEST(ChestCtPhantom, RibsAreBoneOnBothSides) {
    const Volume v = makeChestCtPhantom(128);
    // Rib 5 at its side (phi = 0): x = a, y = yBack - drop * 80 / 155.
    const double grow = std::sin(3.14159265358979 * 6.0 / 12.0);
    const double a = 95.0 + 45.0 * grow;
    const double y = 150.0 - 26.0 * 5 - 45.0 * 80.0 / 155.0;
    for (double side : {-1.0, 1.0}) {
        EXPECT_GT(huAt(v, side * a, y, -10.0), 250.0) << "rib centre, side " << side;
        EXPECT_LT(huAt(v, side * (a - 16.0), y, -10.0), 100.0) << "inside the rib, side " << side;
    }
}

TEST(ChestCtPhantom, IsDeterministicAndClampsItsSize) {
    const Volume a = makeChestCtPhantom(32);
    const Volume b = makeChestCtPhantom(32);
    EXPECT_EQ(a.voxels, b.voxels);
    auto tiny = makeDemoVolume("demo:chest-ct:4");
    ASSERT_TRUE(tiny.ok());
    EXPECT_EQ(tiny->dims.x, 16);
}

TEST(TfPresetLibrary, EveryBuiltInPresetParsesInMenuOrder) {
    auto presets = builtInPresets();
    ASSERT_TRUE(presets.ok()) << presets.message();
    std::vector<std::string> names;
    for (const TfPresetInfo& p : *presets) {
        names.push_back(p.name);
        EXPECT_FALSE(p.description.empty()) << p.name;
        EXPECT_GE(p.points.size(), 2u) << p.name;
        auto loaded = TransferFunction::load(p.name, {-1024.0, 3071.0});
        EXPECT_TRUE(loaded.ok()) << p.name;
    }
    EXPECT_EQ(names,
              (std::vector<std::string>{"ct-skin-bone", "ct-bone", "ct-soft-tissue", "ct-lung",
                                        "mri-brain", "generic", "grey-ramp", "cornell"}));
    const TfPresetInfo& skin = presets->front();
    EXPECT_TRUE(skin.dataDomain);
    EXPECT_EQ(skin.modality, "CT");
    EXPECT_EQ(skin.points.front().value, -1024.0) << "data-domain values are kept in HU";
}

TEST(TfPresetLibrary, DefaultPresetFollowsTheVolume) {
    EXPECT_EQ(defaultPresetFor(makeChestCtPhantom(16)), "ct-skin-bone");
    Volume rescaledCt(glm::ivec3(2), ScalarType::UInt8);
    rescaledCt.modality = "CT";
    rescaledCt.setValue(1, 1, 1, 255.0);
    EXPECT_EQ(defaultPresetFor(rescaledCt), "ct-bone") << "CT not in HU";
    Volume mr(glm::ivec3(2), ScalarType::UInt16);
    mr.modality = "MR";
    EXPECT_EQ(defaultPresetFor(mr), "mri-brain");
    EXPECT_EQ(defaultPresetFor(makeHardCornellBox(8)), "cornell");
    EXPECT_EQ(defaultPresetFor(makeSheppLoganPhantom(8)), "generic");
}

}  // namespace
}  // namespace obscura
