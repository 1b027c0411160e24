// Headerless raw volumes: layout from the name or a JSON sidecar.
#include <gtest/gtest.h>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::dataPath;
using test::TempDir;

TEST(RawLoader, ReadsBuckyFromName) {
    auto v = loadVolume(dataPath("bucky_32x32x32_uint8.raw"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(32));
    EXPECT_EQ(v->type, ScalarType::UInt8);
    EXPECT_EQ(v->valueRange().max, 255.0);
    EXPECT_EQ(v->name, "bucky_32x32x32_uint8");
}

TEST(RawLoader, ReadsGzippedInt16HeadsqRange) {
    auto v = loadVolume(dataPath("headsq_64x64x93_int16.raw.gz"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(64, 64, 93));
    EXPECT_EQ(v->type, ScalarType::Int16);
    // MANIFEST: values 0-3926 (a byte-order mistake would give negatives).
    EXPECT_EQ(v->valueRange().min, 0.0);
    EXPECT_EQ(v->valueRange().max, 3926.0);
}

TEST(RawLoader, SidecarGivesSpacingForLidc) {
    TempDir dir;
    const auto link = dir / "chest.raw.gz";
    std::filesystem::create_symlink(dataPath("lidc2_chest_ct_256x256x133_uint8.raw.gz"), link);
    test::writeText(
        dir / "chest.raw.gz.json",
        R"({"dims": [256, 256, 133], "type": "uint8", "spacing": [1.40625, 1.40625, 2.5],
                        "modality": "CT"})");
    auto v = loadVolume(link);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(256, 256, 133));
    EXPECT_EQ(v->spacing, glm::dvec3(1.40625, 1.40625, 2.5));
    EXPECT_EQ(v->modality, "CT");
    // Loading the sidecar itself loads the data it describes.
    auto viaJson = loadVolume(dir / "chest.raw.gz.json");
    ASSERT_TRUE(viaJson.ok()) << viaJson.message();
    EXPECT_EQ(viaJson->voxels, v->voxels);
}

TEST(RawLoader, BigEndianTokenAndSidecarEndian) {
    TempDir dir;
    const std::vector<std::uint8_t> be = {0x01, 0x02, 0x00, 0x10};  // 258, 16 big-endian
    test::writeBytes(dir / "v_2x1x1_uint16_be.raw", be);
    auto v = loadVolume(dir / "v_2x1x1_uint16_be.raw");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(0, 0, 0), 258.0);
    EXPECT_EQ(v->valueAt(1, 0, 0), 16.0);

    test::writeBytes(dir / "plain.raw", be);
    test::writeText(dir / "plain.raw.json", R"({"dims":[2,1,1],"type":"int16","endian":"big"})");
    auto s = loadVolume(dir / "plain.raw");
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(s->type, ScalarType::Int16);
    EXPECT_EQ(s->valueAt(0, 0, 0), 258.0);
}

TEST(RawLoader, ConvertsUnsupportedTypes) {
    TempDir dir;
    std::vector<std::uint8_t> bytes;
    test::appendValue<double>(bytes, -1.5);
    test::appendValue<double>(bytes, 1e6);
    test::writeBytes(dir / "d_2x1x1_float64.raw", bytes);
    auto v = loadVolume(dir / "d_2x1x1_float64.raw");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 0), -1.5);
    EXPECT_EQ(v->valueAt(1, 0, 0), 1e6);

    const std::vector<std::uint8_t> s8 = {0x80, 0x7f};
    test::writeBytes(dir / "c_2x1x1_int8.raw", s8);
    auto c = loadVolume(dir / "c_2x1x1_int8.raw");
    ASSERT_TRUE(c.ok()) << c.message();
    EXPECT_EQ(c->type, ScalarType::Int16);
    EXPECT_EQ(c->valueAt(0, 0, 0), -128.0);
    EXPECT_EQ(c->valueAt(1, 0, 0), 127.0);
}

TEST(RawLoader, SizeMismatchIsAnError) {
    TempDir dir;
    const auto file = dir / "short_4x4x4_uint8.raw";
    test::writeBytes(file, std::vector<std::uint8_t>(63));
    EXPECT_LOAD_ERROR(loadVolume(file), file, "truncated");
    const auto big = dir / "long_4x4x4_uint8.raw";
    test::writeBytes(big, std::vector<std::uint8_t>(65));
    EXPECT_LOAD_ERROR(loadVolume(big), big, "needs 64");
}

TEST(RawLoader, TruncatedGzipIsAnError) {
    TempDir dir;
    std::vector<std::uint8_t> data(4096, 7);
    auto gz = test::gzipBytes(data.data(), data.size());
    gz.resize(gz.size() / 2);
    const auto file = dir / "cut_16x16x16_uint8.raw.gz";
    test::writeBytes(file, gz);
    EXPECT_LOAD_ERROR(loadVolume(file), file, "truncated");
}

TEST(RawLoader, GzipLargerThanNameSaysIsAnError) {
    TempDir dir;
    std::vector<std::uint8_t> data(5000, 7);
    const auto gz = test::gzipBytes(data.data(), data.size());
    const auto file = dir / "more_16x16x16_uint8.raw.gz";
    test::writeBytes(file, gz);
    EXPECT_LOAD_ERROR(loadVolume(file), file, "larger");
}

TEST(RawLoader, HugeDimsInNameHitTheLimit) {
    TempDir dir;
    const auto file = dir / "huge_100000x100000x100000_uint8.raw";
    test::writeBytes(file, std::vector<std::uint8_t>(16));
    EXPECT_LOAD_ERROR(loadVolume(file), file, "limit");
    const auto overflow = dir / "o_99999999999999999999x2x2_uint8.raw";
    test::writeBytes(overflow, std::vector<std::uint8_t>(16));
    EXPECT_LOAD_ERROR(loadVolume(overflow), overflow, "limit");
}

TEST(RawLoader, MaxBytesLimitIsEnforcedBeforeReading) {
    LoadLimits limits;
    limits.maxBytes = 1000;
    const auto file = dataPath("bucky_32x32x32_uint8.raw");
    EXPECT_LOAD_ERROR(loadVolume(file, limits), file, "limit");
    // Also for compressed data: the claimed size is refused before inflating.
    const auto gz = dataPath("lidc2_chest_ct_256x256x133_uint8.raw.gz");
    EXPECT_LOAD_ERROR(loadVolume(gz, limits), gz, "LoadLimits::maxBytes");
}

TEST(RawLoader, NameWithoutLayoutIsAnError) {
    TempDir dir;
    const auto noDims = dir / "mystery_uint8.raw";
    test::writeBytes(noDims, std::vector<std::uint8_t>(8));
    EXPECT_LOAD_ERROR(loadVolume(noDims), noDims, "no dimensions");
    const auto noType = dir / "mystery_2x2x2.raw";
    test::writeBytes(noType, std::vector<std::uint8_t>(8));
    EXPECT_LOAD_ERROR(loadVolume(noType), noType, "no voxel type");
}

TEST(RawLoader, BadSidecarIsAnError) {
    TempDir dir;
    const auto file = dir / "x.raw";
    test::writeBytes(file, std::vector<std::uint8_t>(8));
    test::writeText(dir / "x.raw.json", "{ not json");
    EXPECT_LOAD_ERROR(loadVolume(file), file, "not valid JSON");
    test::writeText(dir / "x.raw.json", R"({"dims":[2,2,2],"type":"complex64"})");
    EXPECT_LOAD_ERROR(loadVolume(file), file, "unknown type");
    test::writeText(dir / "x.raw.json", R"({"dims":[2,2,-2],"type":"uint8"})");
    EXPECT_LOAD_ERROR(loadVolume(file), file, "dimension");
}

}  // namespace
}  // namespace obscura
