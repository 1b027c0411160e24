// Dispatch by name and the shared data set: every file in MANIFEST.md loads
// with the dims, type and spacing listed there.
#include "obscura/volume/VolumeLoader.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

#include "VolumeTestUtil.h"

namespace obscura {
namespace {

using test::dataPath;

struct ManifestEntry {
    const char* file;
    glm::ivec3 dims;
    ScalarType type;
    glm::dvec3 spacing;
};

// Raw files carry no spacing: the MANIFEST values for lidc2/headsq come from
// vtk.js index.json, so they load with spacing 1 (RawLoaderTest covers sidecars).
const ManifestEntry MANIFEST[] = {
    {"CT_pitch.nii.gz", {175, 248, 58}, ScalarType::UInt8, {0.8125, 0.8125, 2.397}},
    {"lidc2_chest_ct_256x256x133_uint8.raw.gz", {256, 256, 133}, ScalarType::UInt8, {1, 1, 1}},
    {"headsq_64x64x93_int16.raw.gz", {64, 64, 93}, ScalarType::Int16, {1, 1, 1}},
    {"chris_t1.nii.gz", {188, 256, 190}, ScalarType::UInt8, {0.88, 0.88, 0.88}},
    {"HeadMRVolume.mhd", {48, 62, 42}, ScalarType::UInt8, {4, 4, 4}},
    {"FLAIR.nrrd", {124, 160, 140}, ScalarType::UInt8, {1, 1, 1}},
    {"SpinePhantomFreehandReconstructed.mha", {147, 106, 104}, ScalarType::UInt8, {0.5, 0.5, 0.5}},
    {"engine.nii.gz", {256, 256, 128}, ScalarType::UInt8, {1, 1, 1}},
    {"bonsai.nii.gz", {256, 256, 256}, ScalarType::UInt8, {1, 1, 1}},
    {"bucky_32x32x32_uint8.raw", {32, 32, 32}, ScalarType::UInt8, {1, 1, 1}},
    {"tooth.nhdr", {103, 94, 161}, ScalarType::UInt16, {1, 1, 1}},
    {"ironProt.vtk", {68, 68, 68}, ScalarType::UInt8, {1, 1, 1}},
    {"dicom_vsseg001_t1_3slices", {512, 512, 3}, ScalarType::UInt16, {0.41015625, 0.41015625, 1.5}},
};

TEST(VolumeLoader, LoadsEveryManifestFile) {
    for (const ManifestEntry& e : MANIFEST) {
        SCOPED_TRACE(e.file);
        auto v = loadVolume(dataPath(e.file));
        ASSERT_TRUE(v.ok()) << v.message();
        EXPECT_EQ(v->dims, e.dims);
        EXPECT_EQ(v->type, e.type) << scalarTypeName(v->type);
        // FLAIR's spacing is "about 1 mm" (oblique directions).
        const double tol = std::string(e.file) == "FLAIR.nrrd" ? 0.05 : 1e-4;
        for (int i = 0; i < 3; ++i) EXPECT_NEAR(v->spacing[i], e.spacing[i], tol) << i;
        EXPECT_EQ(v->byteSize(), v->voxelCount() * bytesPerVoxel(v->type));
        const ValueRange r = v->valueRange();
        EXPECT_LT(r.min, r.max) << "constant volume";
        EXPECT_FALSE(v->name.empty());
        // Directions stay orthonormal for every format.
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(glm::length(v->direction[c]), 1.0, 1e-4);
    }
}

TEST(VolumeLoader, MeasuresLoadTimes) {
    for (const char* file : {"bonsai.nii.gz", "chris_t1.nii.gz"}) {
        const auto t0 = std::chrono::steady_clock::now();
        auto v = loadVolume(dataPath(file));
        const auto ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
        ASSERT_TRUE(v.ok()) << v.message();
        std::printf("[ timing   ] loadVolume(%s): %.1f ms\n", file, ms);
        EXPECT_LT(ms, 5000.0);
    }
}

TEST(VolumeLoader, UnknownExtensionNamesFileAndFormats) {
    test::TempDir dir;
    const auto file = dir / "volume.xyz";
    test::writeText(file, "hello");
    auto v = loadVolume(file);
    EXPECT_LOAD_ERROR(v, file, "unknown volume format");
    EXPECT_NE(v.message().find("NIfTI"), std::string::npos) << v.message();
}

TEST(VolumeLoader, MissingFileIsAnError) {
    const auto file = dataPath("does_not_exist.nii.gz");
    EXPECT_LOAD_ERROR(loadVolume(file), file, "no such file");
}

TEST(VolumeLoader, GarbageWithKnownExtensionsIsAnError) {
    test::TempDir dir;
    std::vector<std::uint8_t> garbage(5000);
    for (std::size_t i = 0; i < garbage.size(); ++i) {
        garbage[i] = static_cast<std::uint8_t>((i * 7919u) >> 3);
    }
    for (const char* name : {"g.nii", "g.nii.gz", "g.nrrd", "g.nhdr", "g.mhd", "g.mha", "g.vtk",
                             "g.vti", "g.tif", "g.dcm", "g_4x4x4_uint8.raw.gz"}) {
        SCOPED_TRACE(name);
        const auto file = dir / name;
        test::writeBytes(file, garbage);
        auto v = loadVolume(file);
        ASSERT_FALSE(v.ok());
        EXPECT_NE(v.message().find(name), std::string::npos) << v.message();
    }
}

TEST(VolumeLoader, EmptyFilesAreErrors) {
    test::TempDir dir;
    for (const char* name : {"e.nii", "e.nrrd", "e.mha", "e.vtk", "e.vti", "e_2x2x2_uint8.raw"}) {
        SCOPED_TRACE(name);
        const auto file = dir / name;
        test::writeText(file, "");
        auto v = loadVolume(file);
        ASSERT_FALSE(v.ok());
        EXPECT_NE(v.message().find(name), std::string::npos) << v.message();
    }
}

// Cut and corrupted copies of the real files: errors, never crashes (run under ASan too).
TEST(VolumeLoader, TruncatedAndCorruptedCopiesNeverCrash) {
    test::TempDir dir;
    const char* files[] = {"FLAIR.nrrd",
                           "SpinePhantomFreehandReconstructed.mha",
                           "ironProt.vtk",
                           "CT_pitch.nii.gz",
                           "headsq_64x64x93_int16.raw.gz",
                           "dicom_vsseg001_t1_3slices/1-001.dcm"};
    for (const char* name : files) {
        const auto full = test::readBytes(dataPath(name));
        const std::string base = std::filesystem::path(name).filename().string();
        for (double fraction : {0.001, 0.02, 0.3, 0.999}) {
            SCOPED_TRACE(std::string(name) + " cut at " + std::to_string(fraction));
            const auto file = dir / ("cut_" + base);
            test::writeBytes(file, full.data(), static_cast<std::size_t>(fraction * full.size()));
            auto v = loadVolume(file);
            ASSERT_FALSE(v.ok());
            EXPECT_NE(v.message().find("cut_" + base), std::string::npos) << v.message();
        }
        // Flip bytes in the first 2 KiB (headers): any outcome but a crash is fine.
        std::uint32_t seed = 12345;
        for (int round = 0; round < 8; ++round) {
            auto bytes = full;
            for (int k = 0; k < 16; ++k) {
                seed = seed * 1664525u + 1013904223u;
                bytes[(seed >> 8) % std::min<std::size_t>(2048, bytes.size())] ^=
                    static_cast<std::uint8_t>(seed >> 24);
            }
            const auto file = dir / ("flip_" + base);
            test::writeBytes(file, bytes);
            auto v = loadVolume(file);
            if (!v.ok()) {
                EXPECT_NE(v.message().find("flip_" + base), std::string::npos) << v.message();
            }
        }
    }
}

TEST(VolumeLoader, DemoSpecsGoThroughLoadVolume) {
    auto v = loadVolume("demo:cornell:16");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(16));
}

TEST(VolumeLoader, SupportedFormatsListsEveryLoader) {
    const std::string formats = supportedVolumeFormats();
    for (const char* f : {"NRRD", "NIfTI", "MetaImage", "DICOM", "TIFF", "VTK", ".vti", "raw"}) {
        EXPECT_NE(formats.find(f), std::string::npos) << f;
    }
}

}  // namespace
}  // namespace obscura
