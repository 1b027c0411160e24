// TIFF stacks (read by TiffFile, on libtiff): every page of a multi-page
// TIFF, or the first page of each .tif/.tiff file in a directory (natural
// name order), is a slice. Only the first sample of a pixel is used; spacing
// is 1 (TIFF has no slice spacing).
#include <glm/gtc/packing.hpp>

#include <algorithm>
#include <cctype>
#include <cstring>

#include "volume/FormatLoaders.h"
#include "volume/LoaderSupport.h"
#include "volume/TiffFile.h"
#include "volume/VoxelDecode.h"

namespace obscura::loader {

namespace {

// "slice2.tif" before "slice10.tif".
bool naturalLess(const std::string& a, const std::string& b) {
    std::size_t i = 0;
    std::size_t j = 0;
    while (i < a.size() && j < b.size()) {
        const bool da = std::isdigit(static_cast<unsigned char>(a[i])) != 0;
        const bool db = std::isdigit(static_cast<unsigned char>(b[j])) != 0;
        if (da && db) {
            std::size_t ie = i;
            std::size_t je = j;
            while (ie < a.size() && std::isdigit(static_cast<unsigned char>(a[ie]))) ++ie;
            while (je < b.size() && std::isdigit(static_cast<unsigned char>(b[je]))) ++je;
            std::string_view na = std::string_view(a).substr(i, ie - i);
            std::string_view nb = std::string_view(b).substr(j, je - j);
            while (na.size() > 1 && na.front() == '0') na.remove_prefix(1);
            while (nb.size() > 1 && nb.front() == '0') nb.remove_prefix(1);
            if (na.size() != nb.size()) return na.size() < nb.size();
            if (na != nb) return na < nb;
            i = ie;
            j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i;
            ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

struct Page {
    std::filesystem::path file;
    int index = 0;
};

// The most bytes of samples the page files can hold: their size, or
// maxCodecBytes() of it when the first page is compressed.
Result<std::uint64_t> tiffCanHold(const LoadContext& ctx, const std::vector<Page>& pages,
                                  bool compressed) {
    std::uint64_t total = 0;
    const std::filesystem::path* previous = nullptr;
    for (const Page& page : pages) {
        if (previous && *previous == page.file) continue;
        previous = &page.file;
        auto size = fileSize(ctx, page.file);
        if (!size) return size.error();
        total += *size;
    }
    return compressed ? maxCodecBytes(total) : total;
}

Result<std::vector<Page>> slicesOfDirectory(const LoadContext& ctx,
                                            const std::filesystem::path& path,
                                            const LoadLimits& limits) {
    std::error_code ec;
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(path, ec)) {
        const std::string name = entry.path().filename().string();
        if (entry.is_regular_file(ec) && !startsWith(name, ".") &&
            (endsWithNoCase(name, ".tif") || endsWithNoCase(name, ".tiff"))) {
            files.push_back(entry.path());
        }
        if (files.size() > static_cast<std::size_t>(limits.maxDim)) {
            return ctx.error("more than " + std::to_string(limits.maxDim) +
                             " slices (LoadLimits::maxDim)");
        }
    }
    std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
        return naturalLess(a.filename().string(), b.filename().string());
    });
    if (files.empty()) return ctx.error("no .tif/.tiff files in the directory");
    std::vector<Page> pages;
    for (const auto& f : files) pages.push_back({f, 0});
    return pages;
}

// The first page's layout sets the volume's: checks the sizes against the
// limits and what the files can hold, then allocates the volume.
Result<Volume> allocateStack(const LoadContext& ctx, const std::vector<Page>& pages,
                             const TiffPage& first, const LoadLimits& limits) {
    auto w = checkedDim(ctx, first.width, limits);
    auto h = checkedDim(ctx, first.height, limits);
    if (!w) return w.error();
    if (!h) return h.error();
    const glm::ivec3 dims(*w, *h, static_cast<int>(pages.size()));
    auto disk = checkedPayloadBytes(ctx, dims, first.sampleBytes(), limits);
    if (!disk) return disk.error();
    auto canHold = tiffCanHold(ctx, pages, first.compressed);
    if (!canHold) return canHold.error();
    // Sub-byte samples (bilevel, 4-bit) are stored packed.
    const std::uint64_t stored =
        *disk / first.sampleBytes() * static_cast<std::uint64_t>(first.bitsPerSample) / 8;
    if (Status st = checkPayloadFits(ctx, std::min<std::uint64_t>(stored, *disk), *canHold); !st)
        return st.error();
    return allocateVolume(ctx, dims, storedTypeFor(first.type), limits);
}

bool sameLayout(const TiffPage& a, const TiffPage& b) {
    return a.width == b.width && a.height == b.height && a.bitsPerSample == b.bitsPerSample &&
           a.type == b.type && a.halfFloat == b.halfFloat;
}

// Half floats widen here: DiskType has no 16-bit float.
void storeSlice(const TiffPage& page, const std::byte* samples, std::size_t count, std::byte* dst) {
    if (!page.halfFloat) {
        convertVoxels(samples, page.type, !isLittleEndianHost(), count, dst);
        return;
    }
    for (std::size_t i = 0; i < count; ++i) {
        std::uint16_t half = 0;
        std::memcpy(&half, samples + 2 * i, 2);
        const float value = glm::unpackHalf1x16(half);
        std::memcpy(dst + 4 * i, &value, 4);
    }
}

}  // namespace

Result<Volume> loadTiff(const std::filesystem::path& path, const LoadLimits& limits) {
    const LoadContext ctx{"loadTiff()", path, limits.root};
    std::error_code ec;
    std::vector<Page> pages;
    std::optional<TiffFile> file;
    std::filesystem::path openFile;
    if (std::filesystem::is_directory(path, ec)) {
        auto slices = slicesOfDirectory(ctx, path, limits);
        if (!slices) return slices.error();
        pages = std::move(slices.value());
    } else {
        if (!std::filesystem::is_regular_file(path, ec)) return ctx.error("no such file");
        auto opened = TiffFile::open(ctx, path, path.filename().string(), limits.maxBytes);
        if (!opened) return opened.error();
        auto count = opened->countPages(limits.maxDim);
        if (!count) return ctx.error(count.message());
        for (int i = 0; i < *count; ++i) pages.push_back({path, i});
        file = std::move(opened.value());
        openFile = path;
    }

    std::optional<Volume> volume;
    std::optional<TiffPage> first;
    std::vector<std::byte> samples;
    for (std::size_t z = 0; z < pages.size(); ++z) {
        const Page& page = pages[z];
        const std::string pageName = page.file.filename().string() +
                                     (page.index ? " page " + std::to_string(page.index) : "");
        if (!file || openFile != page.file) {
            auto opened =
                TiffFile::open(ctx, page.file, page.file.filename().string(), limits.maxBytes);
            if (!opened) return opened.error();
            file = std::move(opened.value());
            openFile = page.file;
        }
        if (Status st = file->selectPage(page.index); !st)
            return ctx.error(pageName + ": " + st.message());
        auto layout = file->describePage();
        if (!layout) return ctx.error(pageName + ": " + layout.message());
        if (!volume) {
            auto v = allocateStack(ctx, pages, *layout, limits);
            if (!v) return v.error();
            volume = std::move(v.value());
            first = *layout;
        } else if (!sameLayout(*layout, *first)) {
            return ctx.error(pageName + " differs in size or pixel type from the first slice");
        }
        const std::size_t sliceVoxels =
            static_cast<std::size_t>(volume->dims.x) * static_cast<std::size_t>(volume->dims.y);
        const std::uint64_t volumeBytes = volume->voxels.size();
        const std::uint64_t sliceBytes = sliceVoxels * first->sampleBytes();
        if (Status st = checkBudget(ctx, volumeBytes, sliceBytes, limits); !st) return st.error();
        samples.resize(sliceBytes);
        const std::uint64_t stripBudget = limits.maxBytes - volumeBytes - sliceBytes;
        if (Status st = file->readFirstSamples(*layout, samples.data(), stripBudget); !st)
            return ctx.error(pageName + ": " + st.message());
        std::byte* dst = volume->voxels.data() + z * sliceVoxels * bytesPerVoxel(volume->type);
        storeSlice(*layout, samples.data(), sliceVoxels, dst);
    }
    volume->name = volumeNameFromPath(path);
    volume->invalidateCache();
    return std::move(*volume);
}

}  // namespace obscura::loader
