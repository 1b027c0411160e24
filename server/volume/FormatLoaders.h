#pragma once
// One entry point per file format; loadVolume() dispatches to them by name.
// Patient space is DICOM's LPS throughout: RAS sources (NIfTI, NRRD "RAS")
// are converted so Volume::origin/direction mean the same for every format.
#include <filesystem>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "obscura/volume/VolumeLoader.h"

namespace obscura::loader {

// headerOnly: everything but the voxels (readVolumeHeader), after the same
// checks of the header against the file.
Result<Volume> loadRaw(const std::filesystem::path& path, const LoadLimits& limits,
                       bool headerOnly = false);
Result<Volume> loadNrrd(const std::filesystem::path& path, const LoadLimits& limits,
                        bool headerOnly = false);
Result<Volume> loadNifti(const std::filesystem::path& path, const LoadLimits& limits);
Result<Volume> loadMetaImage(const std::filesystem::path& path, const LoadLimits& limits);
// A directory of slices, or one file: then its series from the same directory.
Result<Volume> loadDicom(const std::filesystem::path& path, const LoadLimits& limits);
// A multi-page TIFF, or a directory of single-page .tif slices (name order).
Result<Volume> loadTiff(const std::filesystem::path& path, const LoadLimits& limits);
Result<Volume> loadVtkLegacy(const std::filesystem::path& path, const LoadLimits& limits);
Result<Volume> loadVti(const std::filesystem::path& path, const LoadLimits& limits);

// Whether a file looks like DICOM Part 10 ("DICM" at offset 128).
bool hasDicomMagic(const std::filesystem::path& file);

}  // namespace obscura::loader
