#pragma once
// A pyramid file (PyramidFormat.h) opened for reading. Opening validates the
// header, the index and every record against the file's real size, so a
// truncated or damaged file is refused before anything is allocated from
// its numbers; readBrick() checks the brick's checksum before decompressing
// into a buffer of the size the geometry (not the file) gives. Thread-safe
// (pread, one zstd context per call).
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "obscura/bricks/PyramidFormat.h"
#include "obscura/util/Result.h"

namespace obscura {

class PyramidFile {
  public:
    PyramidFile() = default;
    ~PyramidFile();
    PyramidFile(const PyramidFile&) = delete;
    PyramidFile& operator=(const PyramidFile&) = delete;
    PyramidFile(PyramidFile&& other) noexcept;
    PyramidFile& operator=(PyramidFile&& other) noexcept;

    // `verifyBricks`: also checks every brick's checksum (reads all data).
    static Result<PyramidFile> open(const std::filesystem::path& path, bool verifyBricks = false);

    const PyramidHeader& header() const { return mHeader; }
    const PyramidGeometry& geometry() const { return mHeader.geometry; }
    const BrickRecord& record(std::uint64_t index) const { return mRecords[index]; }
    // Decompresses brick `index` into `out` (geometry().brickBytes() bytes).
    Status readBrick(std::uint64_t index, std::span<std::byte> out) const;

  private:
    Status readAt(std::uint64_t offset, std::span<std::byte> out) const;
    Status verifyEveryBrick() const;

    int mFd = -1;
    PyramidHeader mHeader;
    std::vector<BrickRecord> mRecords;
};

}  // namespace obscura
