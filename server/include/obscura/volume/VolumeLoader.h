#pragma once
// Loads a volume from a file or directory, picking the format from the name.
#include <cstdint>
#include <filesystem>
#include <string>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// What a header may do with a data file it names (NRRD "data file", MetaImage
// ElementDataFile, a raw file's JSON sidecar, an Analyze/NIfTI .img).
enum class DetachedData : std::uint8_t {
    InsideRoot,  // followed when it resolves (symbolic links too) inside LoadLimits::root
    Refused,     // an upload is one file: any second file is refused
};

// The budget and the confinement of one load: hostile headers can claim
// absurd sizes and name any file, so every loader checks both before it
// allocates or opens a second file.
struct LoadLimits {
    // Largest sum of voxel buffers one load holds at once (the decoded volume
    // plus a conversion buffer); also the largest file read whole.
    std::uint64_t maxBytes = 4ull << 30;
    // Largest dimension along one axis.
    int maxDim = 8192;
    DetachedData detachedData = DetachedData::InsideRoot;
    // Detached data files must resolve inside this directory; empty: inside
    // the header's own directory. Error messages name files relative to it.
    std::filesystem::path root;
};

// Supported: raw (dims in the name "name_WxHxD_type.raw[.gz]" or a JSON sidecar
// "file.raw.json"), NRRD (.nrrd/.nhdr), NIfTI-1 (.nii/.nii.gz), MetaImage
// (.mhd/.mha), DICOM series (directory), TIFF stack (.tif/.tiff, multi-page or
// a directory of slices), legacy VTK structured points (.vtk), VTK XML image
// data (.vti). Errors name the file and the problem.
Result<Volume> loadVolume(const std::filesystem::path& path, const LoadLimits& limits = {});

// Raw and NRRD files: the volume loadVolume() would give (dims, stored type,
// spacing, origin, direction, name, modality) without its voxels, read from
// the header alone, after the same checks. Other formats: an error.
Result<Volume> readVolumeHeader(const std::filesystem::path& path, const LoadLimits& limits = {});

// Comma-separated list of the supported formats, for usage messages.
std::string supportedVolumeFormats();

}  // namespace obscura
