#pragma once
// A raw or NRRD (attached, raw encoding) volume file mapped read-only into
// memory: the pyramid converter reads it slice by slice and the kernel pages
// it in and out, so a volume larger than RAM converts in bounded memory.
// Headers are hostile: sizes are checked against the file before use.
// It can also view a volume already in memory (a retrieved PACS series),
// so the same converter bricks it.
#include <cstddef>
#include <cstdint>
#include <filesystem>

#include <glm/glm.hpp>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

class MappedVolumeFile {
  public:
    MappedVolumeFile() = default;
    ~MappedVolumeFile();
    MappedVolumeFile(const MappedVolumeFile&) = delete;
    MappedVolumeFile& operator=(const MappedVolumeFile&) = delete;
    MappedVolumeFile(MappedVolumeFile&& other) noexcept;
    MappedVolumeFile& operator=(MappedVolumeFile&& other) noexcept;

    // ".nrrd": attached header, raw encoding, little endian, 3 dimensions.
    // ".raw": the layout from the name, "name_WxHxD_type.raw" (type uint8,
    // uint16 or int16), as the raw loader reads it.
    static Result<MappedVolumeFile> open(const std::filesystem::path& path);
    // Headerless data at `offset` with the given layout.
    static Result<MappedVolumeFile> openRaw(const std::filesystem::path& path, glm::ivec3 dims,
                                            ScalarType type, std::uint64_t offset = 0);
    // The voxels of `volume`, borrowed (it must outlive the view and stay
    // unchanged): uint8, uint16 or int16. `fingerprint` names its content
    // (a pyramid made from it records it).
    static Result<MappedVolumeFile> view(const Volume& volume, std::uint64_t fingerprint);

    glm::ivec3 dims() const { return mDims; }
    ScalarType type() const { return mType; }
    std::size_t sliceBytes() const { return mSliceBytes; }
    std::uint64_t dataBytes() const { return mSliceBytes * static_cast<std::uint64_t>(mDims.z); }
    const std::byte* slice(int z) const;
    // The pages of slices [zBegin, zEnd) are not needed again soon: dropped
    // from this mapping (the resident set), kept in the page cache. A view
    // of memory keeps them (dropping anonymous pages would zero them).
    void release(int zBegin, int zEnd) const;
    // Size and modification time of the file, hashed: a cache made from an
    // older file of the same name is stale.
    std::uint64_t fingerprint() const { return mFingerprint; }
    explicit operator bool() const { return mMap != nullptr; }

  private:
    void reset();

    int mFd = -1;
    void* mMap = nullptr;
    std::size_t mMapBytes = 0;
    std::uint64_t mOffset = 0;
    glm::ivec3 mDims{0};
    ScalarType mType = ScalarType::UInt8;
    std::size_t mSliceBytes = 0;
    std::uint64_t mFingerprint = 0;
    bool mBorrowed = false;  // a view of memory: nothing to unmap or release
};

}  // namespace obscura
