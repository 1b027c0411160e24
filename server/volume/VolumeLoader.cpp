// Picks the format loader from the file name (or directory contents).
#include "obscura/volume/VolumeLoader.h"

#include "obscura/volume/DemoVolumes.h"
#include "volume/FormatLoaders.h"
#include "volume/LoaderSupport.h"

namespace obscura {

namespace {

using loader::endsWithNoCase;

Result<Volume> loadDirectory(const std::filesystem::path& path, const LoadLimits& limits) {
    std::error_code ec;
    bool anyTiff = false;
    bool anyDicom = false;
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        if (!entry.is_regular_file(ec)) continue;
        const std::string name = entry.path().filename().string();
        anyTiff = anyTiff || endsWithNoCase(name, ".tif") || endsWithNoCase(name, ".tiff");
        anyDicom = anyDicom || endsWithNoCase(name, ".dcm") || loader::hasDicomMagic(entry.path());
    }
    if (ec) return loader::LoadContext{"loadVolume()", path, limits.root}.error(ec.message());
    if (anyTiff && !anyDicom) return loader::loadTiff(path, limits);
    return loader::loadDicom(path, limits);
}

}  // namespace

Result<Volume> loadVolume(const std::filesystem::path& path, const LoadLimits& limits) {
    const std::string text = path.string();
    // Lets every place that takes a path also take the built-in volumes.
    if (loader::startsWith(text, "demo:")) return makeDemoVolume(text);

    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) return loadDirectory(path, limits);
    const loader::LoadContext ctx{"loadVolume()", path, limits.root};
    if (!std::filesystem::exists(path, ec)) return ctx.error("no such file or directory");
    const std::string name = path.filename().string();
    const auto is = [&](const char* suffix) { return endsWithNoCase(name, suffix); };
    if (is(".nii") || is(".nii.gz") || is(".hdr") || is(".hdr.gz")) {
        return loader::loadNifti(path, limits);
    }
    if (is(".nrrd") || is(".nhdr")) return loader::loadNrrd(path, limits);
    if (is(".mhd") || is(".mha")) return loader::loadMetaImage(path, limits);
    if (is(".vtk")) return loader::loadVtkLegacy(path, limits);
    if (is(".vti")) return loader::loadVti(path, limits);
    if (is(".tif") || is(".tiff")) return loader::loadTiff(path, limits);
    if (is(".dcm") || is(".dicom") || is(".ima")) return loader::loadDicom(path, limits);
    if (is(".json") && (is(".raw.json") || is(".raw.gz.json"))) {
        // The sidecar names the data file it describes.
        return loader::loadRaw(path.parent_path() / path.stem(), limits);
    }
    if (is(".raw") || is(".raw.gz") || is(".bin") || is(".dat")) {
        return loader::loadRaw(path, limits);
    }
    if (loader::hasDicomMagic(path)) return loader::loadDicom(path, limits);
    return ctx.error("unknown volume format (extension of '" + name +
                     "'); supported: " + supportedVolumeFormats());
}

Result<Volume> readVolumeHeader(const std::filesystem::path& path, const LoadLimits& limits) {
    const std::string name = path.filename().string();
    const auto is = [&](const char* suffix) { return endsWithNoCase(name, suffix); };
    if (is(".nrrd") || is(".nhdr")) return loader::loadNrrd(path, limits, /*headerOnly=*/true);
    if (is(".raw") || is(".raw.gz")) return loader::loadRaw(path, limits, /*headerOnly=*/true);
    const loader::LoadContext ctx{"readVolumeHeader()", path, limits.root};
    return ctx.error("only raw and NRRD headers are read without their voxels");
}

std::string supportedVolumeFormats() {
    return "raw (name_WxHxD_type.raw[.gz] or .raw + .raw.json sidecar), NRRD (.nrrd, .nhdr), "
           "NIfTI-1 (.nii, .nii.gz, .hdr/.img), MetaImage (.mhd, .mha), DICOM (.dcm or a "
           "directory), TIFF stack (.tif, .tiff, or a directory of slices), legacy VTK (.vtk), "
           "VTK XML image data (.vti), demo:phantom, demo:cornell, demo:cornell-hard";
}

}  // namespace obscura
