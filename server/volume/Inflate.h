#pragma once
// Streaming zlib/gzip decompression (zlib's inflate, the header type is
// auto-detected) that never produces more output than the caller asks for:
// hostile files cannot make a loader allocate beyond LoadLimits.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "obscura/util/Result.h"
#include "volume/LoaderSupport.h"

namespace obscura::loader {

class InflateStream {
  public:
    // Decompresses `file` starting at byte `offset` (for data after a text header).
    static Result<InflateStream> open(const LoadContext& ctx, const std::filesystem::path& file,
                                      std::uint64_t offset);

    InflateStream(InflateStream&&) noexcept;
    InflateStream& operator=(InflateStream&&) noexcept;
    ~InflateStream();

    // Fills dst with exactly n decompressed bytes, else "truncated" / "corrupt".
    Status readExact(std::byte* dst, std::size_t n);
    Status skip(std::uint64_t n);
    // Reads at most n bytes; returns how many (fewer only at the end of the stream).
    Result<std::size_t> readSome(std::byte* dst, std::size_t n);
    std::uint64_t produced() const;

  private:
    struct Impl;
    explicit InflateStream(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> mImpl;
};

// True when the file starts with the gzip magic 1f 8b.
bool hasGzipMagic(const std::filesystem::path& file);

// Inflates a complete in-memory zlib/gzip stream into exactly dstLen bytes.
Status inflateBuffer(const LoadContext& ctx, const std::byte* src, std::size_t srcLen,
                     std::byte* dst, std::size_t dstLen);

}  // namespace obscura::loader
