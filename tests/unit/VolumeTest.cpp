// The in-memory model: typed access, clamping, value range and histogram.
#include "obscura/volume/Volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>

namespace obscura {
namespace {

TEST(Volume, AllocatesZeroedVoxels) {
    Volume v({4, 3, 2}, ScalarType::Int16);
    EXPECT_EQ(v.voxelCount(), 24u);
    EXPECT_EQ(v.byteSize(), 48u);
    for (int z = 0; z < 2; ++z)
        for (int y = 0; y < 3; ++y)
            for (int x = 0; x < 4; ++x) EXPECT_EQ(v.valueAt(x, y, z), 0.0);
}

TEST(Volume, ScalarTypeSizesAndNames) {
    EXPECT_EQ(bytesPerVoxel(ScalarType::UInt8), 1u);
    EXPECT_EQ(bytesPerVoxel(ScalarType::UInt16), 2u);
    EXPECT_EQ(bytesPerVoxel(ScalarType::Int16), 2u);
    EXPECT_EQ(bytesPerVoxel(ScalarType::Float32), 4u);
    EXPECT_STREQ(scalarTypeName(ScalarType::UInt16), "uint16");
    EXPECT_STREQ(scalarTypeName(ScalarType::Float32), "float32");
}

TEST(Volume, XVariesFastest) {
    Volume v({3, 2, 2}, ScalarType::UInt8);
    v.setValue(1, 0, 0, 7);
    v.setValue(0, 1, 0, 8);
    v.setValue(0, 0, 1, 9);
    const auto* d = v.dataAs<std::uint8_t>();
    EXPECT_EQ(d[1], 7);
    EXPECT_EQ(d[3], 8);
    EXPECT_EQ(d[6], 9);
}

TEST(Volume, SetValueClampsAndRounds) {
    Volume u8({2, 1, 1}, ScalarType::UInt8);
    u8.setValue(0, 0, 0, 300.0);
    u8.setValue(1, 0, 0, -5.0);
    EXPECT_EQ(u8.valueAt(0, 0, 0), 255.0);
    EXPECT_EQ(u8.valueAt(1, 0, 0), 0.0);
    Volume i16({2, 1, 1}, ScalarType::Int16);
    i16.setValue(0, 0, 0, -40000.0);
    i16.setValue(1, 0, 0, 12.6);
    EXPECT_EQ(i16.valueAt(0, 0, 0), -32768.0);
    EXPECT_EQ(i16.valueAt(1, 0, 0), 13.0);
    Volume u16({1, 1, 1}, ScalarType::UInt16);
    u16.setValue(0, 0, 0, 70000.0);
    EXPECT_EQ(u16.valueAt(0, 0, 0), 65535.0);
    Volume f({1, 1, 1}, ScalarType::Float32);
    f.setValue(0, 0, 0, -1.25);
    EXPECT_EQ(f.valueAt(0, 0, 0), -1.25);
}

TEST(Volume, ValueRangeIsCachedUntilInvalidated) {
    Volume v({4, 1, 1}, ScalarType::Int16);
    v.setValue(0, 0, 0, -10);
    v.setValue(3, 0, 0, 20);
    EXPECT_EQ(v.valueRange().min, -10.0);
    EXPECT_EQ(v.valueRange().max, 20.0);
    v.dataAs<std::int16_t>()[1] = 100;  // direct edit: stale until invalidated
    EXPECT_EQ(v.valueRange().max, 20.0);
    v.invalidateCache();
    EXPECT_EQ(v.valueRange().max, 100.0);
    v.setValue(2, 0, 0, 500);  // setValue invalidates by itself
    EXPECT_EQ(v.valueRange().max, 500.0);
}

TEST(Volume, ValueRangeIgnoresNonFiniteFloats) {
    Volume v({3, 1, 1}, ScalarType::Float32);
    v.dataAs<float>()[0] = std::numeric_limits<float>::quiet_NaN();
    v.dataAs<float>()[1] = -2.5f;
    v.dataAs<float>()[2] = 4.0f;
    v.invalidateCache();
    EXPECT_EQ(v.valueRange().min, -2.5);
    EXPECT_EQ(v.valueRange().max, 4.0);
    const auto h = v.histogram(2);
    EXPECT_EQ(h[0] + h[1], 2u);  // the NaN is not counted
}

TEST(Volume, HistogramCountsEveryVoxel) {
    Volume v({10, 10, 1}, ScalarType::UInt8);
    for (int i = 0; i < 100; ++i) v.setValue(i % 10, i / 10, 0, i < 50 ? 0 : 255);
    const auto h = v.histogram(4);
    ASSERT_EQ(h.size(), 4u);
    EXPECT_EQ(h[0], 50u);
    EXPECT_EQ(h[1], 0u);
    EXPECT_EQ(h[3], 50u);  // the max value lands in the last bin
    EXPECT_EQ(std::accumulate(h.begin(), h.end(), std::uint64_t{0}), 100u);
}

TEST(Volume, Histogram256BinsOfUInt8AreExactValues) {
    Volume v({256, 1, 1}, ScalarType::UInt8);
    for (int i = 0; i < 256; ++i) v.setValue(i, 0, 0, i);
    const auto h = v.histogram(256);
    for (int i = 0; i < 256; ++i) EXPECT_EQ(h[static_cast<std::size_t>(i)], 1u) << i;
}

// Integer volumes bin a count per stored value; the bins and the range must
// be those of binning every voxel by its value (the definition, here), for
// signed values too, across the whole range of the type and with a bin count
// that does not divide it.
template <typename T>
void expectTheBinsOfEveryVoxel(ScalarType type, int bins) {
    Volume v({97, 31, 5}, type);
    std::uint32_t state = 12345;
    T* data = v.dataAs<T>();
    for (std::size_t i = 0; i < v.voxelCount(); ++i) {
        state = state * 1664525u + 1013904223u;
        data[i] = static_cast<T>(state >> 16);
    }
    data[3] = std::numeric_limits<T>::lowest();
    data[7] = std::numeric_limits<T>::max();
    v.invalidateCache();
    const auto h = v.histogram(bins);  // before valueRange(): it sets the range
    const ValueRange range = v.valueRange();
    EXPECT_EQ(range.min, static_cast<double>(std::numeric_limits<T>::lowest()));
    EXPECT_EQ(range.max, static_cast<double>(std::numeric_limits<T>::max()));
    std::vector<std::uint64_t> expected(static_cast<std::size_t>(bins), 0);
    const double scale = bins / (range.max - range.min);
    for (std::size_t i = 0; i < v.voxelCount(); ++i) {
        const double pos = (static_cast<double>(data[i]) - range.min) * scale;
        ++expected[std::min<std::size_t>(bins - 1, pos <= 0.0 ? 0 : static_cast<std::size_t>(pos))];
    }
    EXPECT_EQ(h, expected);
}

TEST(Volume, IntegerHistogramsAreThoseOfEveryVoxelsValue) {
    expectTheBinsOfEveryVoxel<std::uint8_t>(ScalarType::UInt8, 37);
    expectTheBinsOfEveryVoxel<std::uint16_t>(ScalarType::UInt16, 256);
    expectTheBinsOfEveryVoxel<std::int16_t>(ScalarType::Int16, 255);
}

TEST(Volume, AHistogramOfANarrowSignedRangeSetsThatRange) {
    Volume v({3, 1, 1}, ScalarType::Int16);
    v.setValue(0, 0, 0, -1024);
    v.setValue(1, 0, 0, -1000);
    v.setValue(2, 0, 0, 3071);
    v.invalidateCache();
    const auto h = v.histogram(4);
    EXPECT_EQ(v.valueRange().min, -1024.0);
    EXPECT_EQ(v.valueRange().max, 3071.0);
    EXPECT_EQ(h, (std::vector<std::uint64_t>{2, 0, 0, 1}));
}

TEST(Volume, HistogramOfConstantVolumeAndBadBinCount) {
    Volume v({2, 2, 2}, ScalarType::Float32);
    const auto h = v.histogram(8);
    EXPECT_EQ(h[0], 8u);
    EXPECT_TRUE(v.histogram(0).empty());
    EXPECT_TRUE(v.histogram(-3).empty());
}

TEST(Volume, NormalisedMapsRangeToUnitInterval) {
    Volume v({2, 1, 1}, ScalarType::Int16);
    v.setValue(0, 0, 0, -100);
    v.setValue(1, 0, 0, 300);
    EXPECT_DOUBLE_EQ(v.normalised(-100), 0.0);
    EXPECT_DOUBLE_EQ(v.normalised(100), 0.5);
    EXPECT_DOUBLE_EQ(v.normalised(300), 1.0);
    EXPECT_DOUBLE_EQ(v.normalised(1000), 1.0);
    Volume flat({1, 1, 1}, ScalarType::UInt8);
    EXPECT_DOUBLE_EQ(flat.normalised(0), 0.0);
}

TEST(Volume, DefaultGeometryIsIdentity) {
    Volume v({1, 1, 1}, ScalarType::UInt8);
    EXPECT_EQ(v.spacing, glm::dvec3(1.0));
    EXPECT_EQ(v.origin, glm::dvec3(0.0));
    EXPECT_EQ(v.direction, glm::dmat3(1.0));
    Volume empty;
    EXPECT_EQ(empty.voxelCount(), 0u);
    EXPECT_EQ(empty.valueRange().max, 0.0);
}

}  // namespace
}  // namespace obscura
