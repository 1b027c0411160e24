// DICOM series: the shared 3-slice MR series and synthetic series written with DCMTK.
#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcfilefo.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <gtest/gtest.h>

#include "VolumeTestUtil.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

using test::dataPath;
using test::TempDir;

const char* const SERIES = "dicom_vsseg001_t1_3slices";

TEST(DicomLoader, ReadsThreeSliceSeriesSortedWithSpacing) {
    auto v = loadVolume(dataPath(SERIES));
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(512, 512, 3));
    EXPECT_EQ(v->type, ScalarType::UInt16);
    EXPECT_DOUBLE_EQ(v->spacing.x, 0.41015625);
    EXPECT_DOUBLE_EQ(v->spacing.y, 0.41015625);
    EXPECT_NEAR(v->spacing.z, 1.5, 1e-6);
    EXPECT_NEAR(v->origin.z, -92.0, 1e-3);  // lowest slice first
    EXPECT_NEAR(v->direction[2].z, 1.0, 1e-6);
    EXPECT_EQ(v->modality, "MR");
    EXPECT_GT(v->valueRange().max, 100.0);
}

TEST(DicomLoader, SingleFileLoadsItsSeriesAndNameOrderDoesNotMatter) {
    auto whole = loadVolume(dataPath(SERIES));
    ASSERT_TRUE(whole.ok()) << whole.message();
    auto one = loadVolume(dataPath(std::string(SERIES) + "/1-002.dcm"));
    ASSERT_TRUE(one.ok()) << one.message();
    EXPECT_EQ(one->dims.z, 3);
    EXPECT_EQ(one->voxels, whole->voxels);
    // Names in the opposite order of the slice positions: sorting must use positions.
    TempDir dir;
    std::filesystem::create_symlink(dataPath(std::string(SERIES) + "/1-003.dcm"), dir / "a.dcm");
    std::filesystem::create_symlink(dataPath(std::string(SERIES) + "/1-002.dcm"), dir / "b.dcm");
    std::filesystem::create_symlink(dataPath(std::string(SERIES) + "/1-001.dcm"), dir / "c.dcm");
    auto reversed = loadVolume(dir.path());
    ASSERT_TRUE(reversed.ok()) << reversed.message();
    EXPECT_EQ(reversed->voxels, whole->voxels);
    EXPECT_NEAR(reversed->origin.z, -92.0, 1e-3);
}

void writeSlice(const std::filesystem::path& file, double z, const std::vector<Sint16>& pixels,
                const char* slope = "2", const char* intercept = "-1024") {
    DcmFileFormat ff;
    DcmDataset* ds = ff.getDataset();
    ds->putAndInsertString(DCM_SOPClassUID, UID_CTImageStorage);
    ds->putAndInsertString(
        DCM_SOPInstanceUID,
        ("1.2.826.0.1.3680043.2.1." + std::to_string(static_cast<int>(z * 10 + 500))).c_str());
    ds->putAndInsertString(DCM_SeriesInstanceUID, "1.2.826.0.1.3680043.2.1.99");
    ds->putAndInsertString(DCM_Modality, "CT");
    ds->putAndInsertUint16(DCM_Rows, 2);
    ds->putAndInsertUint16(DCM_Columns, 3);
    ds->putAndInsertUint16(DCM_SamplesPerPixel, 1);
    ds->putAndInsertString(DCM_PhotometricInterpretation, "MONOCHROME2");
    ds->putAndInsertUint16(DCM_BitsAllocated, 16);
    ds->putAndInsertUint16(DCM_BitsStored, 16);
    ds->putAndInsertUint16(DCM_HighBit, 15);
    ds->putAndInsertUint16(DCM_PixelRepresentation, 1);
    ds->putAndInsertString(DCM_ImagePositionPatient, ("10\\20\\" + std::to_string(z)).c_str());
    ds->putAndInsertString(DCM_ImageOrientationPatient, "1\\0\\0\\0\\1\\0");
    ds->putAndInsertString(DCM_PixelSpacing, "0.5\\0.25");
    ds->putAndInsertString(DCM_RescaleSlope, slope);
    ds->putAndInsertString(DCM_RescaleIntercept, intercept);
    ds->putAndInsertUint16Array(DCM_PixelData, reinterpret_cast<const Uint16*>(pixels.data()),
                                static_cast<unsigned long>(pixels.size()));
    ASSERT_TRUE(ff.saveFile(file.c_str(), EXS_LittleEndianExplicit).good());
}

TEST(DicomLoader, RescalesAndSortsSyntheticCtSeries) {
    TempDir dir;
    writeSlice(dir / "s1.dcm", 5.0, {0, 1, 2, 3, 4, 5});
    writeSlice(dir / "s2.dcm", 0.0, {-10, 0, 0, 0, 0, 1000});
    writeSlice(dir / "s3.dcm", 2.5, {7, 7, 7, 7, 7, 7});
    auto v = loadVolume(dir.path());
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->dims, glm::ivec3(3, 2, 3));
    EXPECT_EQ(v->type, ScalarType::Int16);
    EXPECT_EQ(v->modality, "CT");
    EXPECT_NEAR(v->spacing.z, 2.5, 1e-9);
    EXPECT_EQ(v->spacing.x, 0.25);  // PixelSpacing is (row, column) spacing
    EXPECT_EQ(v->spacing.y, 0.5);
    EXPECT_NEAR(v->origin.z, 0.0, 1e-9);
    EXPECT_EQ(v->valueAt(0, 0, 0), -10 * 2 - 1024);
    EXPECT_EQ(v->valueAt(2, 1, 0), 1000 * 2 - 1024);
    EXPECT_EQ(v->valueAt(0, 0, 1), 7 * 2 - 1024);
    EXPECT_EQ(v->valueAt(2, 1, 2), 5 * 2 - 1024);
}

TEST(DicomLoader, FractionalRescaleGivesFloat) {
    TempDir dir;
    writeSlice(dir / "a.dcm", 0.0, {1, 2, 3, 4, 5, 6}, "0.5", "0");
    writeSlice(dir / "b.dcm", 1.0, {1, 2, 3, 4, 5, 6}, "0.5", "0");
    auto v = loadVolume(dir.path());
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_EQ(v->type, ScalarType::Float32);
    EXPECT_EQ(v->valueAt(0, 0, 1), 0.5);
}

TEST(DicomLoader, DuplicatePositionsAreAnError) {
    TempDir dir;
    writeSlice(dir / "a.dcm", 1.0, {1, 2, 3, 4, 5, 6});
    writeSlice(dir / "b.dcm", 1.0, {1, 2, 3, 4, 5, 6});
    auto v = loadVolume(dir.path());
    EXPECT_LOAD_ERROR(v, dir.path(), "same position");
}

TEST(DicomLoader, BrokenSeriesAreErrors) {
    TempDir dir;
    test::writeText(dir / "junk.dcm", "definitely not DICOM");
    EXPECT_LOAD_ERROR(loadVolume(dir.path()), dir.path(), "no DICOM images");
    EXPECT_LOAD_ERROR(loadVolume(dir / "junk.dcm"), "junk.dcm", "junk.dcm");
    TempDir empty;
    std::filesystem::create_directory(empty / "series");
    EXPECT_LOAD_ERROR(loadVolume(empty / "series"), "series", "no DICOM images");
    TempDir cut;
    const auto full = test::readBytes(dataPath(std::string(SERIES) + "/1-001.dcm"));
    test::writeBytes(cut / "cut.dcm", full.data(), full.size() - 100000);
    auto r = loadVolume(cut / "cut.dcm");
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("cut"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace obscura
