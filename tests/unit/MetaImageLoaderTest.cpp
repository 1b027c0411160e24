// MetaImage: detached .mhd, LOCAL compressed .mha, geometry, broken files.
#include <gtest/gtest.h>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::dataPath;
using test::TempDir;

TEST(MetaImageLoader, ReadsDetachedHeadMr) {
    auto v = loadVolume(dataPath("HeadMRVolume.mhd"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(48, 62, 42));
    EXPECT_EQ(v->type, ScalarType::UInt8);
    EXPECT_EQ(v->spacing, glm::dvec3(4.0));
}

TEST(MetaImageLoader, ReadsCompressedLocalUltrasound) {
    auto v = loadVolume(dataPath("SpinePhantomFreehandReconstructed.mha"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(147, 106, 104));
    EXPECT_EQ(v->spacing, glm::dvec3(0.5));
    EXPECT_NEAR(v->origin.x, -74.5217, 1e-9);
    EXPECT_NEAR(v->origin.y, 165.573, 1e-9);
    EXPECT_NEAR(v->origin.z, 29.072, 1e-9);
    EXPECT_GT(v->valueRange().max, 100.0);
}

TEST(MetaImageLoader, BigEndianDoubleAndTransformMatrix) {
    TempDir dir;
    std::vector<std::uint8_t> data;
    test::appendValue<double>(data, 2.5, true);
    test::appendValue<double>(data, -7.0, true);
    const auto file = dir / "d.mha";
    std::string header =
        "ObjectType = Image\nNDims = 3\nDimSize = 2 1 1\nElementType = MET_DOUBLE\n"
        "ElementByteOrderMSB = True\nElementSpacing = 1 2 3\nOffset = 5 6 7\n"
        "TransformMatrix = 0 1 0 -1 0 0 0 0 1\nModality = MET_MOD_CT\nElementDataFile = LOCAL\n";
    std::vector<std::uint8_t> bytes(header.begin(), header.end());
    bytes.insert(bytes.end(), data.begin(), data.end());
    test::writeBytes(file, bytes);
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 0), 2.5);
    EXPECT_EQ(v->valueAt(1, 0, 0), -7.0);
    EXPECT_EQ(v->spacing, glm::dvec3(1, 2, 3));
    EXPECT_EQ(v->origin, glm::dvec3(5, 6, 7));
    EXPECT_EQ(v->direction[0], glm::dvec3(0, 1, 0));
    EXPECT_EQ(v->direction[1], glm::dvec3(-1, 0, 0));
    EXPECT_EQ(v->modality, "CT");
}

TEST(MetaImageLoader, MissingDataFileIsAnError) {
    TempDir dir;
    const auto file = dir / "gone.mhd";
    test::writeText(file,
                    "NDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                    "ElementDataFile = gone.raw\n");
    auto v = loadVolume(file);
    EXPECT_LOAD_ERROR(v, file, "does not exist");
    EXPECT_NE(v.message().find("gone.raw"), std::string::npos);
}

TEST(MetaImageLoader, TruncatedAndCorruptDataAreErrors) {
    TempDir dir;
    const auto file = dir / "short.mha";
    test::writeText(file,
                    "NDims = 3\nDimSize = 4 4 4\nElementType = MET_SHORT\n"
                    "ElementDataFile = LOCAL\nabc");
    EXPECT_LOAD_ERROR(loadVolume(file), file, "truncated: need 128 bytes");
    const auto bad = dir / "corrupt.mha";
    test::writeText(bad,
                    "NDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
                    "CompressedData = True\nElementDataFile = LOCAL\nthis is not zlib");
    EXPECT_LOAD_ERROR(loadVolume(bad), bad, "corrupt compressed data");
    std::vector<std::uint8_t> data(64, 5);
    auto z = test::zlibBytes(data.data(), data.size());
    z.resize(z.size() - 4);
    std::string header =
        "NDims = 3\nDimSize = 8 8 8\nElementType = MET_UCHAR\n"
        "CompressedData = True\nElementDataFile = LOCAL\n";
    std::vector<std::uint8_t> bytes(header.begin(), header.end());
    bytes.insert(bytes.end(), z.begin(), z.end());
    const auto cut = dir / "cut.mha";
    test::writeBytes(cut, bytes);
    EXPECT_LOAD_ERROR(loadVolume(cut), cut, "truncated");
}

TEST(MetaImageLoader, HostileHeadersAreErrors) {
    TempDir dir;
    const auto huge = dir / "huge.mhd";
    test::writeText(huge,
                    "NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_UCHAR\n"
                    "ElementDataFile = LOCAL\n");
    EXPECT_LOAD_ERROR(loadVolume(huge), huge, "limit");
    const auto type = dir / "type.mhd";
    test::writeText(type,
                    "NDims = 3\nDimSize = 1 1 1\nElementType = MET_FANCY\n"
                    "ElementDataFile = LOCAL\n");
    EXPECT_LOAD_ERROR(loadVolume(type), type, "ElementType");
    const auto noData = dir / "nodata.mhd";
    test::writeText(noData, "NDims = 3\nDimSize = 1 1 1\n");
    EXPECT_LOAD_ERROR(loadVolume(noData), noData, "ElementDataFile");
    const auto channels = dir / "rgb.mha";
    test::writeText(channels,
                    "NDims = 3\nDimSize = 1 1 1\nElementType = MET_UCHAR\n"
                    "ElementNumberOfChannels = 3\nElementDataFile = LOCAL\nabc");
    EXPECT_LOAD_ERROR(loadVolume(channels), channels, "ElementNumberOfChannels");
}

}  // namespace
}  // namespace obscura
