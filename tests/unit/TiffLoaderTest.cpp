// TIFF stacks through OpenImageIO (files written by a minimal TIFF writer).
#include <gtest/gtest.h>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::TempDir;

std::vector<std::uint8_t> u16Page(std::initializer_list<std::uint16_t> values) {
    std::vector<std::uint8_t> out;
    for (auto v : values) test::appendValue<std::uint16_t>(out, v);
    return out;
}

TEST(TiffLoader, ReadsMultiPageUInt16) {
    TempDir dir;
    const auto file = dir / "stack.tif";
    test::writeBytes(file,
                     test::makeTiff(3, 2, 16, 1,
                                    {u16Page({1, 2, 3, 4, 5, 6}), u16Page({10, 20, 30, 40, 50, 60}),
                                     u16Page({100, 200, 300, 400, 500, 60000})}));
    auto v = loadVolume(file);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(3, 2, 3));
    EXPECT_EQ(v->type, ScalarType::UInt16);
    EXPECT_EQ(v->valueAt(1, 0, 0), 2.0);
    EXPECT_EQ(v->valueAt(0, 1, 1), 40.0);
    EXPECT_EQ(v->valueAt(2, 1, 2), 60000.0);
    EXPECT_EQ(v->name, "stack");
}

TEST(TiffLoader, ReadsDirectoryOfSlicesInNaturalOrder) {
    TempDir dir;
    const auto slices = dir / "slices";
    std::filesystem::create_directory(slices);
    for (int i : {1, 2, 10}) {
        test::writeBytes(slices / ("slice" + std::to_string(i) + ".tif"),
                         test::makeTiff(2, 1, 8, 1, {{static_cast<std::uint8_t>(i), 0}}));
    }
    test::writeText(slices / "notes.txt", "ignored");
    auto v = loadVolume(slices);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(2, 1, 3));
    EXPECT_EQ(v->type, ScalarType::UInt8);
    EXPECT_EQ(v->valueAt(0, 0, 0), 1.0);
    EXPECT_EQ(v->valueAt(0, 0, 1), 2.0);
    EXPECT_EQ(v->valueAt(0, 0, 2), 10.0);
}

TEST(TiffLoader, ReadsFloatPages) {
    TempDir dir;
    std::vector<std::uint8_t> page;
    test::appendValue<float>(page, -1.5f);
    test::appendValue<float>(page, 2.25f);
    test::writeBytes(dir / "f.tiff", test::makeTiff(2, 1, 32, 3, {page, page}));
    auto v = loadVolume(dir / "f.tiff");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 1), -1.5);
    EXPECT_EQ(v->valueAt(1, 0, 0), 2.25);
}

TEST(TiffLoader, BrokenStacksAreErrors) {
    TempDir dir;
    auto full = test::makeTiff(64, 64, 8, 1, {std::vector<std::uint8_t>(64 * 64, 9)});
    const auto cut = dir / "cut.tif";
    test::writeBytes(cut, full.data(), 100);
    EXPECT_LOAD_ERROR(loadVolume(cut), cut, "cut.tif");
    const auto huge = dir / "huge.tif";
    test::writeBytes(huge, test::makeTiff(100000, 100000, 8, 1, {{1, 2, 3, 4}}));
    EXPECT_LOAD_ERROR(loadVolume(huge), huge, "limit");
    const auto mixed = dir / "mixed";
    std::filesystem::create_directory(mixed);
    test::writeBytes(mixed / "a.tif", test::makeTiff(2, 1, 8, 1, {{1, 2}}));
    test::writeBytes(mixed / "b.tif", test::makeTiff(1, 2, 8, 1, {{1, 2}}));
    EXPECT_LOAD_ERROR(loadVolume(mixed), "b.tif", "differs");
}

}  // namespace
}  // namespace obscura
