#pragma once
// The on-disk cache of preprocessing results, one file per (volume
// fingerprint, parameters): a versioned header (magic, version, fingerprint,
// dims, parameters, payload sizes, CRC-32 of the payload) followed by the
// codebook and both id volumes, little-endian as in memory on x86/ARM.
// Files are written to a temporary name and renamed, so a reader never sees
// a half-written one; a truncated, corrupt or mismatching file is reported
// as an error (the caller warns and recomputes) and never trusted.
#include <cstdint>
#include <filesystem>
#include <memory>

#include "obscura/util/Result.h"
#include "render/lhist/ClusteredHistograms.h"

namespace obscura {

class LhistCache {
  public:
    explicit LhistCache(std::filesystem::path directory) : mDirectory(std::move(directory)) {}

    const std::filesystem::path& directory() const { return mDirectory; }
    std::filesystem::path pathFor(std::uint64_t fingerprint,
                                  const LhistParameters& parameters) const;

    // Fails when the file is missing ("not cached" in the message), or
    // unreadable, truncated, corrupt or for other dims/parameters.
    Result<std::shared_ptr<const ClusteredHistograms>> load(std::uint64_t fingerprint,
                                                            const LhistParameters& parameters,
                                                            glm::ivec3 dims) const;
    Status store(std::uint64_t fingerprint, const LhistParameters& parameters,
                 const ClusteredHistograms& histograms) const;

  private:
    std::filesystem::path mDirectory;
};

// CRC-32 (IEEE 802.3, as zlib's crc32) of a byte range, continuing `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace obscura
