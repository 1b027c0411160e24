#include "volume/TiffFile.h"

#include <fcntl.h>
#include <tiffio.h>
#include <unistd.h>

#include <algorithm>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <vector>

namespace obscura::loader {

namespace {

// Keeps libtiff's first error for the message; warnings (unknown tags and
// the like) are dropped rather than printed by libtiff's global handler.
int keepFirstError(TIFF*, void* userData, const char* module, const char* fmt, va_list args) {
    auto* error = static_cast<std::string*>(userData);
    if (error->empty()) {
        char text[512];
        std::vsnprintf(text, sizeof text, fmt, args);
        *error = std::string(module ? module : "libtiff") + ": " + text;
    }
    return 1;  // handled: libtiff's global handler stays quiet
}

int dropWarning(TIFF*, void*, const char*, const char*, va_list) {
    return 1;
}

template <typename T>
T fieldOr(TIFF* tif, ttag_t tag, T fallback) {
    T value{};
    return TIFFGetField(tif, tag, &value) == 1 ? value : fallback;
}

// The type a page's first samples are stored as; nothing for samples the
// loader does not read (complex, 3-, 12- or 24-bit, signed sub-byte).
std::optional<DiskType> diskTypeFor(int bits, int format) {
    if (format == SAMPLEFORMAT_IEEEFP) {
        if (bits == 16 || bits == 32) return DiskType::Float32;  // halves widen
        if (bits == 64) return DiskType::Float64;
        return std::nullopt;
    }
    const bool isSigned = format == SAMPLEFORMAT_INT;
    if (!isSigned && format != SAMPLEFORMAT_UINT) return std::nullopt;
    switch (bits) {
        case 1:
        case 2:
        case 4:
            return isSigned ? std::nullopt : std::optional(DiskType::UInt8);
        case 8:
            return isSigned ? DiskType::Int8 : DiskType::UInt8;
        case 16:
            return isSigned ? DiskType::Int16 : DiskType::UInt16;
        case 32:
            return isSigned ? DiskType::Int32 : DiskType::UInt32;
        case 64:
            return isSigned ? DiskType::Int64 : DiskType::UInt64;
        default:
            return std::nullopt;
    }
}

// Copies the first of `stride` samples of `bits` each, `count` times, from
// a row that starts on a byte; sub-byte samples are MSB-first (FillOrder
// is undone by libtiff) and widen to one byte each.
void copyFirstSamples(const std::uint8_t* row, std::size_t count, int stride, int bits,
                      std::byte* dst) {
    if (bits >= 8) {
        const std::size_t bytes = static_cast<std::size_t>(bits) / 8;
        const std::size_t step = bytes * static_cast<std::size_t>(stride);
        for (std::size_t i = 0; i < count; ++i) std::memcpy(dst + i * bytes, row + i * step, bytes);
        return;
    }
    const unsigned mask = (1u << bits) - 1u;
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t bit = i * static_cast<std::size_t>(stride * bits);
        const unsigned shift = 8u - static_cast<unsigned>(bits) - static_cast<unsigned>(bit % 8);
        dst[i] = static_cast<std::byte>((row[bit / 8] >> shift) & mask);
    }
}

}  // namespace

std::size_t TiffPage::sampleBytes() const {
    return bitsPerSample < 8 ? 1 : static_cast<std::size_t>(bitsPerSample) / 8;
}

struct TiffFile::Handle {
    TIFF* tif = nullptr;
    // Written by keepFirstError through libtiff's user data: a stable address.
    std::string error;
    // The strip or tile buffer, kept from page to page of the file.
    std::vector<std::uint8_t> chunk;
    ~Handle() {
        if (tif) TIFFClose(tif);
    }
};

TiffFile::TiffFile(std::unique_ptr<Handle> handle) : mHandle(std::move(handle)) {}
TiffFile::TiffFile(TiffFile&&) noexcept = default;
TiffFile& TiffFile::operator=(TiffFile&&) noexcept = default;
TiffFile::~TiffFile() = default;

Result<TiffFile> TiffFile::open(const LoadContext& ctx, const std::filesystem::path& file,
                                const std::string& shownName, std::uint64_t maxAlloc) {
    auto handle = std::make_unique<Handle>();
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return ctx.error("cannot open " + shownName + ": " + std::strerror(errno));
    TIFFOpenOptions* options = TIFFOpenOptionsAlloc();
    TIFFOpenOptionsSetMaxSingleMemAlloc(
        options, static_cast<tmsize_t>(std::min<std::uint64_t>(maxAlloc, INT64_MAX)));
    TIFFOpenOptionsSetErrorHandlerExtR(options, keepFirstError, &handle->error);
    TIFFOpenOptionsSetWarningHandlerExtR(options, dropWarning, nullptr);
    // "m": read(), not mmap(): a file cut short under us is an error, not SIGBUS.
    handle->tif = TIFFFdOpenExt(fd, shownName.c_str(), "rm", options);
    TIFFOpenOptionsFree(options);
    if (!handle->tif) {
        ::close(fd);  // libtiff closes the descriptor only once it has opened
        return ctx.error("cannot read " + shownName + " as a TIFF" +
                         (handle->error.empty() ? "" : ": " + handle->error));
    }
    return TiffFile(std::move(handle));
}

// Each operation clears the kept error first, so a failure names its own cause.
Error TiffFile::failure(const std::string& what) const {
    const std::string& why = mHandle->error;
    return Error{what + (why.empty() ? "" : " (" + why + ")")};
}

Result<int> TiffFile::countPages(int maxPages) {
    TIFF* tif = mHandle->tif;
    mHandle->error.clear();
    if (!TIFFSetDirectory(tif, 0)) return failure("cannot read the first page");
    int pages = 1;
    while (TIFFReadDirectory(tif)) {
        if (++pages > maxPages) {
            return Error{"more pages than the limit of " + std::to_string(maxPages) +
                         " (LoadLimits::maxDim)"};
        }
    }
    // TIFFReadDirectory() also returns 0 on a broken page: only the error says which.
    if (!mHandle->error.empty()) return failure("page " + std::to_string(pages) + " is broken");
    return pages;
}

Status TiffFile::selectPage(int page) {
    TIFF* tif = mHandle->tif;
    mHandle->error.clear();
    // The next page is read on from the current one: TIFFSetDirectory()
    // walks the chain from the first page, so a stack read page by page
    // that way is quadratic (8000 pages: 47 s, against 54 ms read on).
    const bool next = page > 0 && TIFFCurrentDirectory(tif) == static_cast<tdir_t>(page - 1);
    if (!(next ? TIFFReadDirectory(tif) : TIFFSetDirectory(tif, static_cast<tdir_t>(page))))
        return failure("cannot read page " + std::to_string(page));
    return {};
}

Result<TiffPage> TiffFile::describePage() const {
    TIFF* tif = mHandle->tif;
    TiffPage page;
    page.width = fieldOr<std::uint32_t>(tif, TIFFTAG_IMAGEWIDTH, 0);
    page.height = fieldOr<std::uint32_t>(tif, TIFFTAG_IMAGELENGTH, 0);
    std::uint16_t bits = 1, samples = 1, format = SAMPLEFORMAT_UINT, compression = 1;
    TIFFGetFieldDefaulted(tif, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLESPERPIXEL, &samples);
    TIFFGetFieldDefaulted(tif, TIFFTAG_SAMPLEFORMAT, &format);
    TIFFGetFieldDefaulted(tif, TIFFTAG_COMPRESSION, &compression);
    if (format == SAMPLEFORMAT_VOID) format = SAMPLEFORMAT_UINT;
    page.bitsPerSample = bits;
    page.samplesPerPixel = samples;
    page.compressed = compression != COMPRESSION_NONE;
    auto type = diskTypeFor(bits, format);
    if (!type) {
        return Error{"unsupported samples: " + std::to_string(bits) + " bits, sample format " +
                     std::to_string(format)};
    }
    page.type = *type;
    page.halfFloat = format == SAMPLEFORMAT_IEEEFP && bits == 16;
    if (samples < 1) return Error{"no samples per pixel"};
    std::uint16_t photometric = 0;
    std::uint16_t subX = 1, subY = 1;
    if (TIFFGetField(tif, TIFFTAG_PHOTOMETRIC, &photometric) == 1 &&
        photometric == PHOTOMETRIC_YCBCR) {
        TIFFGetFieldDefaulted(tif, TIFFTAG_YCBCRSUBSAMPLING, &subX, &subY);
        if (subX != 1 || subY != 1) return Error{"subsampled YCbCr pages are unsupported"};
    }
    return page;
}

Status TiffFile::readFirstSamples(const TiffPage& page, std::byte* dst, std::uint64_t stripBudget) {
    TIFF* tif = mHandle->tif;
    mHandle->error.clear();
    const bool tiled = TIFFIsTiled(tif) != 0;
    const std::uint64_t chunkBytes = tiled ? TIFFTileSize64(tif) : TIFFStripSize64(tif);
    if (chunkBytes == 0) return failure("the page has no strips or tiles");
    if (chunkBytes > stripBudget) {
        return Error{std::string(tiled ? "a tile" : "a strip") + " of " +
                     std::to_string(chunkBytes) + " bytes exceeds the load budget"};
    }
    const bool separate = fieldOr<std::uint16_t>(tif, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG) ==
                          PLANARCONFIG_SEPARATE;
    // Plane 0 of a separate page holds the first sample alone.
    const int stride = separate ? 1 : page.samplesPerPixel;
    std::vector<std::uint8_t>& chunk = mHandle->chunk;
    chunk.resize(chunkBytes);
    return tiled ? readTiles(page, stride, chunk, dst) : readStrips(page, stride, chunk, dst);
}

Status TiffFile::readStrips(const TiffPage& page, int stride, std::vector<std::uint8_t>& chunk,
                            std::byte* dst) {
    TIFF* tif = mHandle->tif;
    const std::size_t outRow = page.width * page.sampleBytes();
    const std::uint32_t rows = std::clamp<std::uint32_t>(
        fieldOr<std::uint32_t>(tif, TIFFTAG_ROWSPERSTRIP, page.height), 1, page.height);
    const std::uint64_t rowBytes = TIFFScanlineSize64(tif);
    for (std::uint32_t y0 = 0; y0 < page.height; y0 += rows) {
        const std::uint32_t n = std::min(rows, page.height - y0);
        const tmsize_t got = TIFFReadEncodedStrip(tif, TIFFComputeStrip(tif, y0, 0), chunk.data(),
                                                  static_cast<tmsize_t>(chunk.size()));
        if (got < 0 || static_cast<std::uint64_t>(got) < n * rowBytes)
            return failure("cannot decode the strip at row " + std::to_string(y0));
        for (std::uint32_t r = 0; r < n; ++r) {
            copyFirstSamples(chunk.data() + r * rowBytes, page.width, stride, page.bitsPerSample,
                             dst + (y0 + r) * outRow);
        }
    }
    return {};
}

Status TiffFile::readTiles(const TiffPage& page, int stride, std::vector<std::uint8_t>& chunk,
                           std::byte* dst) {
    TIFF* tif = mHandle->tif;
    const std::size_t outBytes = page.sampleBytes();
    const std::uint32_t tileW = fieldOr<std::uint32_t>(tif, TIFFTAG_TILEWIDTH, 0);
    const std::uint32_t tileH = fieldOr<std::uint32_t>(tif, TIFFTAG_TILELENGTH, 0);
    const std::uint64_t tileRowBytes = TIFFTileRowSize64(tif);
    if (tileW == 0 || tileH == 0 || tileRowBytes * tileH > chunk.size())
        return failure("the page's tiles are malformed");
    for (std::uint32_t ty = 0; ty < page.height; ty += tileH) {
        for (std::uint32_t tx = 0; tx < page.width; tx += tileW) {
            const tmsize_t got =
                TIFFReadEncodedTile(tif, TIFFComputeTile(tif, tx, ty, 0, 0), chunk.data(),
                                    static_cast<tmsize_t>(chunk.size()));
            if (got < 0 || static_cast<std::uint64_t>(got) < tileRowBytes * tileH) {
                return failure("cannot decode the tile at " + std::to_string(tx) + "," +
                               std::to_string(ty));
            }
            const std::uint32_t cols = std::min(tileW, page.width - tx);
            const std::uint32_t rows = std::min(tileH, page.height - ty);
            for (std::uint32_t r = 0; r < rows; ++r) {
                copyFirstSamples(chunk.data() + r * tileRowBytes, cols, stride, page.bitsPerSample,
                                 dst + ((ty + r) * std::size_t(page.width) + tx) * outBytes);
            }
        }
    }
    return {};
}

}  // namespace obscura::loader
