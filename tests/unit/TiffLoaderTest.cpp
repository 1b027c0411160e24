// TIFF stacks through libtiff: baseline files from a minimal TIFF writer,
// the other layouts (tiles, planes, sub-byte and half samples, codecs,
// hostile strip sizes) written by libtiff itself.
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>
#include <tiffio.h>

#include <glm/gtc/packing.hpp>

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

// A layout libtiff writes; pages hold every sample, pixel-interleaved.
struct Layout {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    std::uint16_t bits = 8;
    std::uint16_t samples = 1;
    std::uint16_t format = SAMPLEFORMAT_UINT;
    std::uint16_t planar = PLANARCONFIG_CONTIG;
    std::uint16_t compression = COMPRESSION_NONE;
    std::uint32_t rowsPerStrip = 0;  // 0: the height (one strip)
    std::uint32_t tile = 0;          // square tiles of this size; 0: strips
};

// Bytes of `count` samples of layout.bits each, rows padded to a byte.
std::size_t rowBytes(const Layout& l, std::size_t count) {
    return (count * l.bits + 7) / 8;
}

// One plane's rows of a page (plane -1: all samples interleaved); only
// whole-byte samples are split into planes.
std::vector<std::uint8_t> planeOf(const Layout& l, const std::vector<std::uint8_t>& page,
                                  int plane) {
    if (plane < 0) return page;
    const std::size_t bytes = l.bits / 8;
    std::vector<std::uint8_t> out;
    for (std::size_t p = 0; p < std::size_t(l.width) * l.height; ++p) {
        const auto* sample = page.data() + (p * l.samples + plane) * bytes;
        out.insert(out.end(), sample, sample + bytes);
    }
    return out;
}

void writeWithLibtiff(const std::filesystem::path& file, const Layout& l,
                      const std::vector<std::vector<std::uint8_t>>& pages) {
    TIFF* tif = TIFFOpen(file.c_str(), "w");
    ASSERT_NE(tif, nullptr);
    for (const auto& page : pages) {
        TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, l.width);
        TIFFSetField(tif, TIFFTAG_IMAGELENGTH, l.height);
        TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, l.bits);
        TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, l.samples);
        TIFFSetField(tif, TIFFTAG_SAMPLEFORMAT, l.format);
        TIFFSetField(tif, TIFFTAG_PLANARCONFIG, l.planar);
        TIFFSetField(tif, TIFFTAG_COMPRESSION, l.compression);
        TIFFSetField(tif, TIFFTAG_PHOTOMETRIC,
                     l.samples == 3 ? PHOTOMETRIC_RGB : PHOTOMETRIC_MINISBLACK);
        if (l.samples == 2) {
            const std::uint16_t extra = EXTRASAMPLE_UNSPECIFIED;
            TIFFSetField(tif, TIFFTAG_EXTRASAMPLES, 1, &extra);
        }
        const bool separate = l.planar == PLANARCONFIG_SEPARATE;
        const int planes = separate ? l.samples : 1;
        const std::size_t perPixel = separate ? 1 : l.samples;
        for (int plane = 0; plane < planes; ++plane) {
            const auto data = planeOf(l, page, separate ? plane : -1);
            const std::size_t row = rowBytes(l, l.width * perPixel);
            if (l.tile == 0) {
                const std::uint32_t rows = l.rowsPerStrip ? l.rowsPerStrip : l.height;
                if (plane == 0) TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, rows);
                for (std::uint32_t y = 0; y < l.height; y += std::min(rows, l.height)) {
                    std::vector<std::uint8_t> strip(
                        data.begin() + y * row, data.begin() + std::min(y + rows, l.height) * row);
                    ASSERT_GE(
                        TIFFWriteEncodedStrip(tif, TIFFComputeStrip(tif, y, plane), strip.data(),
                                              static_cast<tmsize_t>(strip.size())),
                        0);
                }
                continue;
            }
            if (plane == 0) {
                TIFFSetField(tif, TIFFTAG_TILEWIDTH, l.tile);
                TIFFSetField(tif, TIFFTAG_TILELENGTH, l.tile);
            }
            const std::size_t tileRow = rowBytes(l, l.tile * perPixel);
            for (std::uint32_t ty = 0; ty < l.height; ty += l.tile) {
                for (std::uint32_t tx = 0; tx < l.width; tx += l.tile) {
                    std::vector<std::uint8_t> tile(tileRow * l.tile, 0);
                    const std::size_t x0 = rowBytes(l, tx * perPixel);
                    for (std::uint32_t r = 0; r < l.tile && ty + r < l.height; ++r) {
                        const std::size_t n = std::min(tileRow, row - x0);
                        std::memcpy(tile.data() + r * tileRow, data.data() + (ty + r) * row + x0,
                                    n);
                    }
                    ASSERT_GE(TIFFWriteEncodedTile(tif, TIFFComputeTile(tif, tx, ty, 0, plane),
                                                   tile.data(), static_cast<tmsize_t>(tile.size())),
                              0);
                }
            }
        }
        ASSERT_TRUE(TIFFWriteDirectory(tif));
    }
    TIFFClose(tif);
}

// page[i] = f(i) for every sample i.
template <typename T, typename F>
std::vector<std::uint8_t> samplesOf(std::size_t count, F f) {
    std::vector<std::uint8_t> out;
    for (std::size_t i = 0; i < count; ++i) test::appendValue<T>(out, static_cast<T>(f(i)));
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

// OpenImageIO 2.4 sized its strip buffer from RowsPerStrip unclamped (the
// fuzzer's 4x38 file asked for 512 MiB; 2^31 overflowed its heap buffer).
// A deflate strip with a RowsPerStrip far past the height is one strip.
TEST(TiffLoader, ARowsPerStripPastTheHeightIsOneStrip) {
    TempDir dir;
    for (std::uint32_t rows : {39u, 134217732u, 0x80000000u, 0xFFFFFFFFu}) {
        Layout l{.width = 4,
                 .height = 38,
                 .compression = COMPRESSION_ADOBE_DEFLATE,
                 .rowsPerStrip = rows};
        const auto file = dir / ("rows" + std::to_string(rows) + ".tif");
        writeWithLibtiff(file, l, {samplesOf<std::uint8_t>(4 * 38, [](auto i) { return i; })});
        LoadLimits limits;
        limits.maxBytes = 1 << 20;
        auto v = loadVolume(file, limits);
        ASSERT_TRUE(v.ok()) << rows << ": " << v.message();
        EXPECT_EQ(v->dims, glm::ivec3(4, 38, 1));
        EXPECT_EQ(v->valueAt(3, 37, 0), 151.0) << rows;
    }
}

// Square tiles over the edges, first plane of separate planes, first
// sample of interleaved RGB, LZW and deflate: the first sample each time.
TEST(TiffLoader, ReadsTilesPlanesAndCodecs) {
    TempDir dir;
    const std::uint32_t w = 37, h = 21;
    auto value = [&](std::size_t pixel, int sample) { return (pixel * 7 + sample * 50) % 251; };
    for (const Layout& base :
         {Layout{.tile = 16}, Layout{.samples = 3},
          Layout{.samples = 2, .planar = PLANARCONFIG_SEPARATE},
          Layout{.samples = 2, .planar = PLANARCONFIG_SEPARATE, .tile = 16},
          Layout{.compression = COMPRESSION_LZW, .rowsPerStrip = 5},
          Layout{.samples = 3, .compression = COMPRESSION_ADOBE_DEFLATE, .tile = 16}}) {
        Layout l = base;
        l.width = w;
        l.height = h;
        const std::string name = "t" + std::to_string(l.tile) + "s" + std::to_string(l.samples) +
                                 "p" + std::to_string(l.planar) + "c" +
                                 std::to_string(l.compression) + ".tif";
        writeWithLibtiff(dir / name, l,
                         {samplesOf<std::uint8_t>(w * h * l.samples, [&](std::size_t i) {
                             return value(i / l.samples, static_cast<int>(i % l.samples));
                         })});
        auto v = loadVolume(dir / name);
        ASSERT_TRUE(v.ok()) << name << ": " << v.message();
        EXPECT_EQ(v->dims, glm::ivec3(w, h, 1));
        for (std::uint32_t y : {0u, 15u, 16u, h - 1}) {
            for (std::uint32_t x : {0u, 15u, 16u, w - 1})
                EXPECT_EQ(v->valueAt(x, y, 0), double(value(y * w + x, 0)))
                    << name << " " << x << "," << y;
        }
    }
}

// Pages are read on one from the next (TIFFSetDirectory() per page walks
// the chain from the start: quadratic); each lands in its own slice.
TEST(TiffLoader, ManyPagesLandInOrder) {
    TempDir dir;
    std::vector<std::vector<std::uint8_t>> pages;
    for (int i = 0; i < 300; ++i) pages.push_back({std::uint8_t(i % 251), std::uint8_t(i / 251)});
    writeWithLibtiff(dir / "many.tif", Layout{.width = 2, .height = 1}, pages);
    auto v = loadVolume(dir / "many.tif");
    ASSERT_TRUE(v.ok()) << v.message();
    ASSERT_EQ(v->dims, glm::ivec3(2, 1, 300));
    for (int z : {0, 1, 2, 250, 251, 299}) {
        EXPECT_EQ(v->valueAt(0, 0, z), double(z % 251)) << z;
        EXPECT_EQ(v->valueAt(1, 0, z), double(z / 251)) << z;
    }
}

// Slices may differ in samples per pixel: each is read by its own layout
// (the fuzzer's find: a 4-sample page, then a 1-sample one, read with a
// stride of 4, overran the strip).
TEST(TiffLoader, SlicesWithDifferentSamplesPerPixelAreEachReadByTheirOwn) {
    TempDir dir;
    const auto slices = dir / "slices";
    std::filesystem::create_directory(slices);
    writeWithLibtiff(slices / "a.tif", Layout{.width = 3, .height = 2, .samples = 3},
                     {samplesOf<std::uint8_t>(18, [](std::size_t i) { return i; })});
    writeWithLibtiff(slices / "b.tif", Layout{.width = 3, .height = 2},
                     {samplesOf<std::uint8_t>(6, [](std::size_t i) { return 100 + i; })});
    auto v = loadVolume(slices);
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(2, 1, 0), 15.0);
    EXPECT_EQ(v->valueAt(2, 1, 1), 105.0);
    EXPECT_EQ(v->valueAt(1, 0, 1), 101.0);
}

// Files as another writer lays them out: OpenImageIO's TIFF output (its
// predictors for LZW and deflate, its tiles), two channels, three types.
TEST(TiffLoader, ReadsWhatOpenImageIOWrites) {
    TempDir dir;
    const int w = 37, h = 21;
    auto value = [&](int x, int y) { return double((x * 13 + y * 7) % 200); };
    for (OIIO::TypeDesc type :
         {OIIO::TypeDesc::UINT8, OIIO::TypeDesc::UINT16, OIIO::TypeDesc::FLOAT}) {
        for (const char* compression : {"none", "lzw", "zip", "packbits"}) {
            for (int tile : {0, 16}) {
                OIIO::ImageSpec spec(w, h, 2, type);
                spec.attribute("compression", compression);
                if (tile) spec.tile_width = spec.tile_height = tile;
                std::vector<float> pixels;
                for (int y = 0; y < h; ++y)
                    for (int x = 0; x < w; ++x) {
                        const double v = value(x, y);
                        // Normalised, as OIIO writes floats to integer types.
                        const double scale = type == OIIO::TypeDesc::UINT8    ? 255.0
                                             : type == OIIO::TypeDesc::UINT16 ? 65535.0
                                                                              : 1.0;
                        pixels.push_back(float(v / scale));
                        pixels.push_back(0.5f);
                    }
                const std::string name = std::string(type.c_str()) + "-" + compression + "-" +
                                         std::to_string(tile) + ".tif";
                auto out = OIIO::ImageOutput::create(name);
                ASSERT_TRUE(out && out->open((dir / name).string(), spec)) << name;
                ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data())) << name;
                out->close();
                auto v = loadVolume(dir / name);
                ASSERT_TRUE(v.ok()) << name << ": " << v.message();
                EXPECT_EQ(v->dims, glm::ivec3(w, h, 1)) << name;
                for (int y : {0, 15, 16, h - 1})
                    for (int x : {0, 15, 16, w - 1})
                        EXPECT_NEAR(v->valueAt(x, y, 0), value(x, y), 1e-3)
                            << name << " " << x << "," << y;
            }
        }
    }
}

// 1- and 4-bit samples keep their raw values; half floats widen to float.
TEST(TiffLoader, ReadsSubByteAndHalfSamples) {
    TempDir dir;
    Layout nibbles{.width = 5, .height = 3, .bits = 4};
    // Rows of 5 nibbles pad to 3 bytes: 0x12 0x34 0x50 ...
    std::vector<std::uint8_t> packed;
    for (std::uint32_t y = 0; y < 3; ++y) {
        const std::uint8_t n[5] = {std::uint8_t(y + 1), 2, 3, 4, 15};
        packed.insert(packed.end(), {std::uint8_t(n[0] << 4 | n[1]), std::uint8_t(n[2] << 4 | n[3]),
                                     std::uint8_t(n[4] << 4)});
    }
    writeWithLibtiff(dir / "nibbles.tif", nibbles, {packed});
    auto v = loadVolume(dir / "nibbles.tif");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::UInt8);
    EXPECT_EQ(v->valueAt(0, 2, 0), 3.0);
    EXPECT_EQ(v->valueAt(4, 1, 0), 15.0);
    EXPECT_EQ(v->valueAt(3, 0, 0), 4.0);

    Layout bits{.width = 10, .height = 2, .bits = 1, .tile = 0};
    writeWithLibtiff(dir / "bits.tif", bits, {{0b10110000, 0b01000000, 0b00000000, 0b11000000}});
    v = loadVolume(dir / "bits.tif");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->valueAt(0, 0, 0), 1.0);
    EXPECT_EQ(v->valueAt(1, 0, 0), 0.0);
    EXPECT_EQ(v->valueAt(3, 0, 0), 1.0);
    EXPECT_EQ(v->valueAt(9, 0, 0), 1.0);
    EXPECT_EQ(v->valueAt(9, 1, 0), 1.0);
    EXPECT_EQ(v->valueAt(7, 1, 0), 0.0);

    Layout half{.width = 2, .height = 1, .bits = 16, .format = SAMPLEFORMAT_IEEEFP};
    writeWithLibtiff(dir / "half.tif", half, {samplesOf<std::uint16_t>(2, [](std::size_t i) {
                         return glm::packHalf1x16(i ? -2.5f : 0.125f);
                     })});
    v = loadVolume(dir / "half.tif");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 0), 0.125);
    EXPECT_EQ(v->valueAt(1, 0, 0), -2.5);
}

// OpenImageIO's open() falls back to every other reader it has when its TIFF
// reader refuses a file, and some of them (WebP) allocate what the header
// says; the loader uses the TIFF reader only. A PNM named .tif is an error.
TEST(TiffLoader, AnotherImageFormatNamedTifIsRefused) {
    TempDir dir;
    const auto pnm = dir / "disguised.tif";
    test::writeText(pnm, std::string("P5 2 1 255\n") + '\x01' + '\x02');
    EXPECT_LOAD_ERROR(loadVolume(pnm), pnm, "as a TIFF");
    const auto slices = dir / "slices";
    std::filesystem::create_directory(slices);
    test::writeBytes(slices / "a.tif", test::makeTiff(2, 1, 8, 1, {{1, 2}}));
    test::writeText(slices / "b.tif", std::string("P5 2 1 255\n") + '\x03' + '\x04');
    EXPECT_LOAD_ERROR(loadVolume(slices), "b.tif", "as a TIFF");
}

}  // namespace
}  // namespace obscura
