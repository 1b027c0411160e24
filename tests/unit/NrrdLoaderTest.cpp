// NRRD: attached/detached headers, encodings, geometry and broken files.
#include <gtest/gtest.h>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::dataPath;
using test::TempDir;

TEST(NrrdLoader, ReadsBigEndianToothFromDetachedHeader) {
    auto v = loadVolume(dataPath("tooth.nhdr"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(103, 94, 161));
    EXPECT_EQ(v->type, ScalarType::UInt16);
    EXPECT_EQ(v->spacing, glm::dvec3(1.0));
    // A CT of a tooth in 12 bits or less; read little-endian it would span ~0-65000.
    const ValueRange r = v->valueRange();
    EXPECT_EQ(r.min, 0.0);
    EXPECT_GT(r.max, 500.0);
    EXPECT_LT(r.max, 4096.0);
}

TEST(NrrdLoader, ReadsGzipFlairWithObliqueGeometry) {
    auto v = loadVolume(dataPath("FLAIR.nrrd"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(124, 160, 140));
    EXPECT_EQ(v->type, ScalarType::UInt8);
    // space: left-posterior-superior, so values are taken as written.
    EXPECT_NEAR(v->origin.x, 64.898239135742202, 1e-9);
    EXPECT_NEAR(v->origin.z, -27.92553901672364, 1e-9);
    EXPECT_NEAR(v->direction[0].x, -0.99359200921208746, 1e-6);
    EXPECT_NEAR(v->direction[1].y, -0.95093665139041228, 1e-6);
    EXPECT_GT(v->valueRange().max, 100.0);
}

void writeNrrd(const std::filesystem::path& file, const std::string& header,
               const std::vector<std::uint8_t>& data) {
    std::vector<std::uint8_t> bytes(header.begin(), header.end());
    bytes.insert(bytes.end(), data.begin(), data.end());
    test::writeBytes(file, bytes);
}

TEST(NrrdLoader, AsciiEncodingAndRasSpace) {
    TempDir dir;
    const auto file = dir / "a.nrrd";
    writeNrrd(file,
              "NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 1\nencoding: ascii\n"
              "space: right-anterior-superior\nspace directions: (2,0,0) (0,3,0) (0,0,4)\n"
              "space origin: (1,2,3)\n\n",
              {'-', '5', ' ', '6', '\n', '7', ' ', '8', '\n'});
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Int16);
    EXPECT_EQ(v->valueAt(0, 0, 0), -5.0);
    EXPECT_EQ(v->valueAt(1, 1, 0), 8.0);
    EXPECT_EQ(v->spacing, glm::dvec3(2, 3, 4));
    EXPECT_EQ(v->origin, glm::dvec3(-1, -2, 3));  // RAS -> LPS
    EXPECT_EQ(v->direction[0], glm::dvec3(-1, 0, 0));
}

TEST(NrrdLoader, SkipsTrivialNonSpatialAxis) {
    TempDir dir;
    const auto file = dir / "vec.nrrd";
    writeNrrd(file,
              "NRRD0005\ntype: uint8\ndimension: 4\nsizes: 1 2 1 1\nencoding: raw\n"
              "space directions: none (1,0,0) (0,1,0) (0,0,1)\n\n",
              {3, 4});
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(2, 1, 1));
    EXPECT_EQ(v->valueAt(1, 0, 0), 4.0);
    const auto rgb = dir / "rgb.nrrd";
    writeNrrd(rgb,
              "NRRD0005\ntype: uint8\ndimension: 3\nsizes: 3 1 1\nencoding: raw\n"
              "space directions: none (1,0,0) (0,1,0)\n\n",
              {1, 2, 3});
    EXPECT_LOAD_ERROR(loadVolume(rgb), rgb, "multi-component");
}

TEST(NrrdLoader, DetachedGzipDataWithByteSkip) {
    TempDir dir;
    std::vector<std::uint8_t> payload = {9, 9, 1, 2, 3, 4};  // 2 bytes to skip
    const auto gz = test::gzipBytes(payload.data(), payload.size());
    test::writeBytes(dir / "d.raw.gz", gz);
    test::writeText(dir / "d.nhdr",
                    "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 1\nencoding: gzip\n"
                    "byte skip: 2\ndata file: d.raw.gz\n");
    auto v = loadVolume(dir / "d.nhdr");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(0, 0, 0), 1.0);
    EXPECT_EQ(v->valueAt(1, 1, 0), 4.0);
}

TEST(NrrdLoader, UnknownEncodingIsAnError) {
    TempDir dir;
    const auto file = dir / "enc.nrrd";
    writeNrrd(file, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\nencoding: zip9\n\n", {1});
    EXPECT_LOAD_ERROR(loadVolume(file), file, "unknown encoding 'zip9'");
    const auto bz = dir / "bz.nrrd";
    writeNrrd(bz, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\nencoding: bzip2\n\n", {1});
    EXPECT_LOAD_ERROR(loadVolume(bz), bz, "unsupported encoding");
}

TEST(NrrdLoader, MissingDetachedFileIsAnError) {
    TempDir dir;
    const auto file = dir / "lonely.nhdr";
    test::writeText(file,
                    "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                    "data file: ./lonely.raw\n");
    auto v = loadVolume(file);
    EXPECT_LOAD_ERROR(v, file, "does not exist");
    EXPECT_NE(v.message().find("lonely.raw"), std::string::npos) << v.message();
}

TEST(NrrdLoader, TruncatedRawAndGzipAreErrors) {
    TempDir dir;
    const auto raw = dir / "short.nrrd";
    writeNrrd(raw,
              "NRRD0004\ntype: uint16\ndimension: 3\nsizes: 4 4 4\nendian: little\n"
              "encoding: raw\n\n",
              std::vector<std::uint8_t>(100));
    EXPECT_LOAD_ERROR(loadVolume(raw), raw, "truncated: need 128 bytes");
    const auto full = test::readBytes(dataPath("FLAIR.nrrd"));
    const auto gz = dir / "flair_cut.nrrd";
    test::writeBytes(gz, full.data(), full.size() / 2);
    EXPECT_LOAD_ERROR(loadVolume(gz), gz, "truncated");
}

TEST(NrrdLoader, HostileHeadersAreErrors) {
    TempDir dir;
    const auto huge = dir / "huge.nrrd";
    writeNrrd(huge,
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 100000 100000 100000\n"
              "encoding: raw\n\n",
              {1});
    EXPECT_LOAD_ERROR(loadVolume(huge), huge, "limit");
    const auto magic = dir / "magic.nrrd";
    writeNrrd(magic, "NRRX0004\ntype: uint8\n\n", {1});
    EXPECT_LOAD_ERROR(loadVolume(magic), magic, "NRRD000x magic");
    const auto noType = dir / "notype.nrrd";
    writeNrrd(noType, "NRRD0004\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n\n", {1});
    EXPECT_LOAD_ERROR(loadVolume(noType), noType, "type");
    const auto badSizes = dir / "sizes.nrrd";
    writeNrrd(badSizes, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1\nencoding: raw\n\n", {1});
    EXPECT_LOAD_ERROR(loadVolume(badSizes), badSizes, "sizes");
    const auto badDirs = dir / "dirs.nrrd";
    writeNrrd(badDirs,
              "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 1 1 1\nencoding: raw\n"
              "space directions: (1,0,0) (0,1\n\n",
              {1});
    EXPECT_LOAD_ERROR(loadVolume(badDirs), badDirs, "space directions");
}

}  // namespace
}  // namespace obscura
