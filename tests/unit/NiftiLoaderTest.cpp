// NIfTI-1: shared files, rescaling, orientation and broken headers.
#include <gtest/gtest.h>

#include <cmath>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::dataPath;
using test::TempDir;

// A minimal single-file NIfTI-1 header (348 bytes + 4 extension bytes).
struct NiftiHeader {
    std::vector<std::uint8_t> bytes = std::vector<std::uint8_t>(352, 0);

    NiftiHeader(std::int16_t nx, std::int16_t ny, std::int16_t nz, std::int16_t datatype,
                std::int16_t bitpix) {
        put<std::int32_t>(0, 348);
        put<std::int16_t>(40, 3);
        put<std::int16_t>(42, nx);
        put<std::int16_t>(44, ny);
        put<std::int16_t>(46, nz);
        put<std::int16_t>(48, 1);
        put<std::int16_t>(70, datatype);
        put<std::int16_t>(72, bitpix);
        for (int i = 0; i < 4; ++i) put<float>(76 + 4 * static_cast<std::size_t>(i), 1.0f);
        put<float>(108, 352.0f);
        bytes[123] = 2;  // mm
        std::memcpy(bytes.data() + 344, "n+1\0", 4);
    }
    template <typename T>
    void put(std::size_t offset, T value) {
        std::memcpy(bytes.data() + offset, &value, sizeof(T));
    }
    std::vector<std::uint8_t> with(const std::vector<std::uint8_t>& data) const {
        auto out = bytes;
        out.insert(out.end(), data.begin(), data.end());
        return out;
    }
};

TEST(NiftiLoader, ReadsEngineDims) {
    auto v = loadVolume(dataPath("engine.nii.gz"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(256, 256, 128));
    EXPECT_EQ(v->type, ScalarType::UInt8);
    EXPECT_EQ(v->spacing, glm::dvec3(1.0));
    EXPECT_EQ(v->name, "engine");
}

TEST(NiftiLoader, ReadsObliqueCtPitchOrientation) {
    auto v = loadVolume(dataPath("CT_pitch.nii.gz"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(175, 248, 58));
    EXPECT_NEAR(v->spacing.x, 0.8125, 1e-4);
    EXPECT_NEAR(v->spacing.z, 2.397, 1e-3);
    // Pitched about x: the y and z index axes are tilted, x is not.
    EXPECT_NEAR(std::abs(v->direction[0].x), 1.0, 1e-6);
    EXPECT_GT(std::abs(v->direction[1].z), 0.1);
    EXPECT_GT(std::abs(v->direction[2].y), 0.1);
    EXPECT_NEAR(glm::dot(v->direction[1], v->direction[2]), 0.0, 1e-5);
}

TEST(NiftiLoader, ChrisT1IsRasConvertedToLps) {
    auto v = loadVolume(dataPath("chris_t1.nii.gz"));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(188, 256, 190));
    EXPECT_NEAR(v->spacing.x, 0.88, 1e-5);
    // Increasing i goes to the patient's right in RAS (+x): that is -x in LPS.
    EXPECT_NEAR(v->direction[0].x, -1.0, 1e-6);
    EXPECT_NEAR(v->direction[2].z, 1.0, 1e-6);
}

TEST(NiftiLoader, RescalesIntegerSlopeToInt16) {
    TempDir dir;
    NiftiHeader h(2, 1, 1, 2, 8);  // uint8
    h.put<float>(112, 2.0f);
    h.put<float>(116, -100.0f);
    const auto file = dir / "scaled.nii";
    test::writeBytes(file, h.with({10, 200}));
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Int16);
    EXPECT_EQ(v->valueAt(0, 0, 0), -80.0);
    EXPECT_EQ(v->valueAt(1, 0, 0), 300.0);
}

TEST(NiftiLoader, RescalesFractionalSlopeToFloat) {
    TempDir dir;
    NiftiHeader h(2, 1, 1, 4, 16);  // int16
    h.put<float>(112, 0.5f);
    h.put<float>(116, 1.0f);
    std::vector<std::uint8_t> data;
    test::appendValue<std::int16_t>(data, -3);
    test::appendValue<std::int16_t>(data, 5);
    const auto file = dir / "half.nii";
    test::writeBytes(file, h.with(data));
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 0), -0.5);
    EXPECT_EQ(v->valueAt(1, 0, 0), 3.5);
}

TEST(NiftiLoader, SlopeZeroMeansUnscaledAndInt32BecomesFloat) {
    TempDir dir;
    NiftiHeader h(2, 1, 1, 8, 32);  // int32, scl_slope 0
    std::vector<std::uint8_t> data;
    test::appendValue<std::int32_t>(data, -70000);
    test::appendValue<std::int32_t>(data, 123456);
    const auto file = dir / "i32.nii.gz";
    const auto raw = h.with(data);
    test::writeBytes(file, test::gzipBytes(raw.data(), raw.size()));
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 0), -70000.0);
    EXPECT_EQ(v->valueAt(1, 0, 0), 123456.0);
}

TEST(NiftiLoader, ReadsBigEndianFiles) {
    TempDir dir;
    NiftiHeader h(2, 1, 1, 512, 16);  // uint16
    // Byte-swap every multi-byte field we set by building a big-endian copy.
    std::vector<std::uint8_t> be = h.bytes;
    const auto swap = [&](std::size_t offset, std::size_t n) {
        std::reverse(be.begin() + static_cast<std::ptrdiff_t>(offset),
                     be.begin() + static_cast<std::ptrdiff_t>(offset + n));
    };
    swap(0, 4);
    for (std::size_t o = 40; o < 56; o += 2) swap(o, 2);
    swap(70, 2);
    swap(72, 2);
    for (std::size_t o = 76; o < 108; o += 4) swap(o, 4);
    swap(108, 4);
    be.insert(be.end(), {0x12, 0x34, 0x00, 0x01});
    const auto file = dir / "be.nii";
    test::writeBytes(file, be);
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(0, 0, 0), 0x1234);
    EXPECT_EQ(v->valueAt(1, 0, 0), 1.0);
}

TEST(NiftiLoader, QformRotationAndSpacing) {
    TempDir dir;
    NiftiHeader h(1, 1, 1, 2, 8);
    h.put<std::int16_t>(252, 1);  // qform_code
    // 90 degrees about z: quaternion (a,b,c,d) = (cos45, 0, 0, sin45).
    h.put<float>(264, static_cast<float>(std::sqrt(0.5)));
    h.put<float>(80, 2.0f);
    h.put<float>(84, 3.0f);
    h.put<float>(88, 4.0f);
    h.put<float>(268, 10.0f);
    h.put<float>(272, 20.0f);
    h.put<float>(276, 30.0f);
    const auto file = dir / "q.nii";
    test::writeBytes(file, h.with({1}));
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->spacing, glm::dvec3(2, 3, 4));
    // RAS i axis = +y; in LPS that is -y. Origin (10,20,30) RAS = (-10,-20,30) LPS.
    EXPECT_NEAR(v->direction[0].y, -1.0, 1e-6);
    EXPECT_NEAR(v->direction[1].x, 1.0, 1e-6);
    EXPECT_NEAR(v->origin.x, -10.0, 1e-6);
    EXPECT_NEAR(v->origin.z, 30.0, 1e-6);
}

TEST(NiftiLoader, ReadsHdrImgPair) {
    TempDir dir;
    NiftiHeader h(2, 2, 1, 2, 8);
    std::memcpy(h.bytes.data() + 344, "ni1\0", 4);
    h.put<float>(108, 0.0f);
    test::writeBytes(dir / "pair.hdr", h.bytes.data(), 348);
    test::writeBytes(dir / "pair.img", std::vector<std::uint8_t>{1, 2, 3, 4});
    auto v = loadVolume(dir / "pair.hdr");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(1, 1, 0), 4.0);
    std::filesystem::remove(dir / "pair.img");
    EXPECT_LOAD_ERROR(loadVolume(dir / "pair.hdr"), "pair.hdr", "pair.img is missing");
}

TEST(NiftiLoader, TruncatedDataIsAnError) {
    TempDir dir;
    NiftiHeader h(4, 4, 4, 2, 8);
    const auto file = dir / "short.nii";
    test::writeBytes(file, h.with(std::vector<std::uint8_t>(10)));
    EXPECT_LOAD_ERROR(loadVolume(file), file, "truncated: need 64 bytes");
    const auto header = dir / "halfheader.nii";
    test::writeBytes(header, h.bytes.data(), 200);
    EXPECT_LOAD_ERROR(loadVolume(header), header, "truncated");
}

TEST(NiftiLoader, TruncatedGzipIsAnError) {
    TempDir dir;
    const auto full = test::readBytes(dataPath("engine.nii.gz"));
    const auto file = dir / "engine_cut.nii.gz";
    test::writeBytes(file, full.data(), full.size() / 3);
    EXPECT_LOAD_ERROR(loadVolume(file), file, "truncated");
}

TEST(NiftiLoader, HugeDimsHitTheLimit) {
    TempDir dir;
    NiftiHeader h(32767, 32767, 32767, 2, 8);
    const auto file = dir / "huge.nii";
    test::writeBytes(file, h.with({0, 0, 0, 0}));
    EXPECT_LOAD_ERROR(loadVolume(file), file, "limit");
    LoadLimits roomy;
    roomy.maxDim = 40000;
    EXPECT_LOAD_ERROR(loadVolume(file, roomy), file, "LoadLimits::maxBytes");
}

TEST(NiftiLoader, WrongMagicAndGarbageAreErrors) {
    TempDir dir;
    NiftiHeader h(1, 1, 1, 2, 8);
    std::memcpy(h.bytes.data() + 344, "abc\0", 4);
    const auto file = dir / "magic.nii";
    test::writeBytes(file, h.with({1}));
    EXPECT_LOAD_ERROR(loadVolume(file), file, "magic");
    const auto garbage = dir / "garbage.nii";
    test::writeBytes(garbage, std::vector<std::uint8_t>(400, 0xAB));
    EXPECT_LOAD_ERROR(loadVolume(garbage), garbage, "sizeof_hdr");
    NiftiHeader rgb(1, 1, 1, 128, 24);
    const auto colour = dir / "rgb.nii";
    test::writeBytes(colour, rgb.with({1, 2, 3}));
    EXPECT_LOAD_ERROR(loadVolume(colour), colour, "unsupported datatype");
}

}  // namespace
}  // namespace obscura
