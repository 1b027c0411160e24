#pragma once
// The on-disk layout of a bricked multi-resolution pyramid (".obpyr",
// docs/large-volumes.md). Level 0 is the volume; each further level halves
// every edge (2x2x2 box filter) until one brick holds it. Every level is cut
// into bricks of brickSize^3 voxels that overlap their neighbours by `apron`
// voxels on each side (brickSize - 2 apron interior voxels per axis), so
// trilinear sampling inside a brick never needs another. Bricks are zstd
// frames, written level by level, z-slab by z-slab; a brick whose voxels
// are all one value is stored as that value alone; 16-bit bricks are stored
// as byte planes (splitBytePlanes). The index at the end
// gives every brick's offset, size, checksum and min/max.
//
//   header (128 B) | brick data ... | index (brickCount x 32 B)
//
// All integers little-endian. Everything read back is validated against the
// file before it is used (PyramidFile::open).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

constexpr std::array<char, 8> PYRAMID_MAGIC = {'O', 'B', 'S', 'P', 'Y', 'R', 'M', '1'};
constexpr std::uint32_t PYRAMID_VERSION = 1;
constexpr std::size_t PYRAMID_HEADER_BYTES = 128;
constexpr std::size_t BRICK_RECORD_BYTES = 32;
constexpr int MAX_PYRAMID_LEVELS = 24;
constexpr std::uint32_t BRICK_CONSTANT = 1u;  // no data: every voxel is `min`

struct PyramidLevel {
    glm::ivec3 dims{0};
    glm::ivec3 bricks{0};
    std::uint64_t firstBrick = 0;  // index of its brick (0, 0, 0)
};

// Levels and brick addressing, derived from the volume's size alone.
struct PyramidGeometry {
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::UInt8;
    int brickSize = 64;
    int apron = 1;
    std::vector<PyramidLevel> levels;

    // Fails for sizes outside the supported ranges (edges 1..2^20, brick
    // 8..256 with an even interior, apron 0..4, uint8/uint16/int16).
    static Result<PyramidGeometry> make(glm::ivec3 dims, ScalarType type, int brickSize = 64,
                                        int apron = 1);
    int interior() const { return brickSize - 2 * apron; }
    std::size_t brickVoxels() const;
    std::size_t brickBytes() const { return brickVoxels() * bytesPerVoxel(type); }
    std::uint64_t brickCount() const;
    std::uint64_t brickIndex(int level, glm::ivec3 brick) const;
    // The level-voxel coordinate of the brick's voxel (0, 0, 0), apron
    // included (may be negative: such voxels repeat the border).
    glm::ivec3 brickOrigin(glm::ivec3 brick) const { return brick * interior() - apron; }
};

struct BrickRecord {
    std::uint64_t offset = 0;  // of the zstd frame in the file
    std::uint32_t bytes = 0;   // of the frame; 0 for a constant brick
    std::uint32_t flags = 0;
    std::uint64_t checksum = 0;  // pyramidChecksum of the frame
    std::int32_t min = 0;        // voxel range of the brick, apron included
    std::int32_t max = 0;
};

struct PyramidHeader {
    PyramidGeometry geometry;
    glm::dvec3 spacing{1.0};
    std::uint64_t indexOffset = 0;
    std::uint64_t brickCount = 0;
    std::uint64_t indexChecksum = 0;
    std::uint64_t sourceFingerprint = 0;  // MappedVolumeFile::fingerprint of the source
};

// 16-bit bricks are compressed as byte planes (every low byte, then every
// high byte): the high bytes of 12-bit CT are nearly constant, so zstd
// compresses them far better and faster than interleaved. `planes` and
// `voxels` hold the same number of bytes.
void splitBytePlanes(std::span<const std::byte> voxels, std::vector<std::byte>& planes);
void joinBytePlanes(std::span<const std::byte> planes, std::span<std::byte> voxels);

// A fast 64-bit hash over bytes (word-wise multiply-rotate; not
// cryptographic: it detects damage, not tampering).
std::uint64_t pyramidChecksum(std::span<const std::byte> data);

std::array<std::byte, PYRAMID_HEADER_BYTES> encodeHeader(const PyramidHeader& header);
// Checks magic, version, checksum and every field's range.
Result<PyramidHeader> decodeHeader(std::span<const std::byte> bytes);
void encodeRecord(const BrickRecord& record, std::byte* out);
BrickRecord decodeRecord(const std::byte* in);

}  // namespace obscura
