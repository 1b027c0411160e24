#pragma once
// Loads a volume from a file or directory, picking the format from the name.
#include <cstdint>
#include <filesystem>
#include <string>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

struct LoadLimits {
    // Largest voxel payload any loader may allocate; larger files are refused
    // before allocating (hostile headers can claim absurd sizes).
    std::uint64_t maxBytes = 4ull << 30;
    // Largest dimension along one axis.
    int maxDim = 8192;
};

// Supported: raw (dims in the name "name_WxHxD_type.raw[.gz]" or a JSON sidecar
// "file.raw.json"), NRRD (.nrrd/.nhdr), NIfTI-1 (.nii/.nii.gz), MetaImage
// (.mhd/.mha), DICOM series (directory), TIFF stack (.tif/.tiff, multi-page or
// a directory of slices), legacy VTK structured points (.vtk), VTK XML image
// data (.vti). Errors name the file and the problem.
Result<Volume> loadVolume(const std::filesystem::path& path, const LoadLimits& limits = {});

// Comma-separated list of the supported formats, for usage messages.
std::string supportedVolumeFormats();

}  // namespace obscura
