// One TIFF file read through libtiff: its pages' layouts, and the first
// sample of every pixel of a page (strips or tiles, contiguous or separate
// planes, 1 to 64 bits per sample).
//
// libtiff directly rather than OpenImageIO: OIIO 2.4's TIFF reader sizes
// its strip buffers from the RowsPerStrip tag unclamped (a 223-byte file
// asked for 512 MiB, RowsPerStrip 2^31 overflowed a heap buffer), and its
// open() tries every other format it has on a file that is not a TIFF (a
// 59-byte one reached the WebP reader, which allocated 354 MiB).
// libtiff clamps strips to the image, caps each of its allocations
// (TIFFOpenOptionsSetMaxSingleMemAlloc) and reports errors per file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "volume/LoaderSupport.h"
#include "volume/VoxelDecode.h"

namespace obscura::loader {

// What a page's tags say about its size and samples.
struct TiffPage {
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    int bitsPerSample = 1;
    int samplesPerPixel = 1;
    // The type the first samples are stored as: sub-byte samples widen to
    // uint8 (their raw values), half floats to float32.
    DiskType type = DiskType::UInt8;
    bool halfFloat = false;
    bool compressed = false;

    // Bytes of one extracted sample before conversion (1 for sub-byte).
    std::size_t sampleBytes() const;
};

class TiffFile {
  public:
    // `shownName` is the name libtiff's messages use, so they never carry
    // the server's paths; `maxAlloc` caps every allocation libtiff makes.
    static Result<TiffFile> open(const LoadContext& ctx, const std::filesystem::path& file,
                                 const std::string& shownName, std::uint64_t maxAlloc);

    TiffFile(TiffFile&&) noexcept;
    TiffFile& operator=(TiffFile&&) noexcept;
    ~TiffFile();

    // The number of pages, refusing more than maxPages or a broken page chain.
    Result<int> countPages(int maxPages);
    // Makes `page` (0-based) the current page.
    Status selectPage(int page);
    // The current page's layout; unsupported layouts are errors.
    Result<TiffPage> describePage() const;
    // Reads the first sample of every pixel of the current page into dst,
    // rows packed, page.sampleBytes() each; stripBudget caps the strip or
    // tile buffer this allocates.
    Status readFirstSamples(const TiffPage& page, std::byte* dst, std::uint64_t stripBudget);

  private:
    struct Handle;
    explicit TiffFile(std::unique_ptr<Handle> handle);
    Error failure(const std::string& what) const;
    Status readStrips(const TiffPage& page, int stride, std::vector<std::uint8_t>& chunk,
                      std::byte* dst);
    Status readTiles(const TiffPage& page, int stride, std::vector<std::uint8_t>& chunk,
                     std::byte* dst);

    std::unique_ptr<Handle> mHandle;
};

}  // namespace obscura::loader
