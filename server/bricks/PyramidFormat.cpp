#include "obscura/bricks/PyramidFormat.h"

#include <algorithm>
#include <bit>
#include <cstring>

namespace obscura {
namespace {

constexpr int MAX_EDGE = 1 << 20;

void putU32(std::byte* p, std::uint32_t v) {
    for (int i = 0; i < 4; ++i) p[i] = static_cast<std::byte>(v >> (8 * i));
}
void putU64(std::byte* p, std::uint64_t v) {
    for (int i = 0; i < 8; ++i) p[i] = static_cast<std::byte>(v >> (8 * i));
}
std::uint32_t getU32(const std::byte* p) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(p[i]) << (8 * i);
    return v;
}
std::uint64_t getU64(const std::byte* p) {
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
    return v;
}
void putF64(std::byte* p, double v) {
    putU64(p, std::bit_cast<std::uint64_t>(v));
}
double getF64(const std::byte* p) {
    return std::bit_cast<double>(getU64(p));
}

int halved(int edge) {
    return std::max(1, (edge + 1) / 2);
}

// Header field offsets.
constexpr std::size_t OFF_VERSION = 8, OFF_TYPE = 12, OFF_DIMS = 16, OFF_BRICK = 28, OFF_APRON = 32,
                      OFF_LEVELS = 36, OFF_SPACING = 40, OFF_INDEX = 64, OFF_COUNT = 72,
                      OFF_INDEX_SUM = 80, OFF_SOURCE = 88, OFF_SUM = 120;

}  // namespace

Result<PyramidGeometry> PyramidGeometry::make(glm::ivec3 dims, ScalarType type, int brickSize,
                                              int apron) {
    if (type != ScalarType::UInt8 && type != ScalarType::UInt16 && type != ScalarType::Int16)
        return makeError("PyramidGeometry::make(): only uint8, uint16 and int16 volumes");
    for (int i = 0; i < 3; ++i)
        if (dims[i] < 1 || dims[i] > MAX_EDGE)
            return makeError("PyramidGeometry::make(): edge out of 1..2^20");
    if (brickSize < 8 || brickSize > 256 || apron < 0 || apron > 4 ||
        (brickSize - 2 * apron) % 2 != 0)
        return makeError("PyramidGeometry::make(): brick 8..256 with an even interior, apron 0..4");
    PyramidGeometry g;
    g.dims = dims;
    g.type = type;
    g.brickSize = brickSize;
    g.apron = apron;
    const int inner = g.interior();
    glm::ivec3 level = dims;
    std::uint64_t first = 0;
    while (true) {
        PyramidLevel l;
        l.dims = level;
        l.bricks = (level + inner - 1) / inner;
        l.firstBrick = first;
        first += static_cast<std::uint64_t>(l.bricks.x) * static_cast<std::uint64_t>(l.bricks.y) *
                 static_cast<std::uint64_t>(l.bricks.z);
        g.levels.push_back(l);
        if (l.bricks == glm::ivec3(1)) break;
        if (static_cast<int>(g.levels.size()) >= MAX_PYRAMID_LEVELS)
            return makeError("PyramidGeometry::make(): too many levels");
        level = glm::ivec3(halved(level.x), halved(level.y), halved(level.z));
    }
    return g;
}

std::size_t PyramidGeometry::brickVoxels() const {
    const auto b = static_cast<std::size_t>(brickSize);
    return b * b * b;
}

std::uint64_t PyramidGeometry::brickCount() const {
    const PyramidLevel& last = levels.back();
    return last.firstBrick + static_cast<std::uint64_t>(last.bricks.x) *
                                 static_cast<std::uint64_t>(last.bricks.y) *
                                 static_cast<std::uint64_t>(last.bricks.z);
}

std::uint64_t PyramidGeometry::brickIndex(int level, glm::ivec3 brick) const {
    const PyramidLevel& l = levels[static_cast<std::size_t>(level)];
    return l.firstBrick +
           (static_cast<std::uint64_t>(brick.z) * static_cast<std::uint64_t>(l.bricks.y) +
            static_cast<std::uint64_t>(brick.y)) *
               static_cast<std::uint64_t>(l.bricks.x) +
           static_cast<std::uint64_t>(brick.x);
}

void splitBytePlanes(std::span<const std::byte> voxels, std::vector<std::byte>& planes) {
    const std::size_t n = voxels.size() / 2;
    planes.resize(voxels.size());
    for (std::size_t i = 0; i < n; ++i) {
        planes[i] = voxels[2 * i];
        planes[n + i] = voxels[2 * i + 1];
    }
}

void joinBytePlanes(std::span<const std::byte> planes, std::span<std::byte> voxels) {
    const std::size_t n = voxels.size() / 2;
    for (std::size_t i = 0; i < n; ++i) {
        voxels[2 * i] = planes[i];
        voxels[2 * i + 1] = planes[n + i];
    }
}

std::uint64_t pyramidChecksum(std::span<const std::byte> data) {
    std::uint64_t h = 0x243f6a8885a308d3ull ^ data.size();
    std::size_t i = 0;
    for (; i + 8 <= data.size(); i += 8) {
        std::uint64_t w;
        std::memcpy(&w, data.data() + i, 8);
        h = std::rotl((h ^ w) * 0x9e3779b97f4a7c15ull, 29);
    }
    for (; i < data.size(); ++i) h = (h ^ static_cast<std::uint64_t>(data[i])) * 0x100000001b3ull;
    return h ^ (h >> 32);
}

std::array<std::byte, PYRAMID_HEADER_BYTES> encodeHeader(const PyramidHeader& h) {
    std::array<std::byte, PYRAMID_HEADER_BYTES> out{};
    std::memcpy(out.data(), PYRAMID_MAGIC.data(), PYRAMID_MAGIC.size());
    const PyramidGeometry& g = h.geometry;
    putU32(&out[OFF_VERSION], PYRAMID_VERSION);
    putU32(&out[OFF_TYPE], static_cast<std::uint32_t>(g.type));
    for (int i = 0; i < 3; ++i)
        putU32(&out[OFF_DIMS + 4 * i], static_cast<std::uint32_t>(g.dims[i]));
    putU32(&out[OFF_BRICK], static_cast<std::uint32_t>(g.brickSize));
    putU32(&out[OFF_APRON], static_cast<std::uint32_t>(g.apron));
    putU32(&out[OFF_LEVELS], static_cast<std::uint32_t>(g.levels.size()));
    for (int i = 0; i < 3; ++i) putF64(&out[OFF_SPACING + 8 * i], h.spacing[i]);
    putU64(&out[OFF_INDEX], h.indexOffset);
    putU64(&out[OFF_COUNT], h.brickCount);
    putU64(&out[OFF_INDEX_SUM], h.indexChecksum);
    putU64(&out[OFF_SOURCE], h.sourceFingerprint);
    putU64(&out[OFF_SUM], pyramidChecksum(std::span(out).first(OFF_SUM)));
    return out;
}

Result<PyramidHeader> decodeHeader(std::span<const std::byte> in) {
    if (in.size() < PYRAMID_HEADER_BYTES) return makeError("pyramid header: truncated");
    if (std::memcmp(in.data(), PYRAMID_MAGIC.data(), PYRAMID_MAGIC.size()) != 0)
        return makeError("pyramid header: not a pyramid file (magic)");
    if (getU64(&in[OFF_SUM]) != pyramidChecksum(in.first(OFF_SUM)))
        return makeError("pyramid header: checksum mismatch");
    if (getU32(&in[OFF_VERSION]) != PYRAMID_VERSION)
        return makeError("pyramid header: version " + std::to_string(getU32(&in[OFF_VERSION])));
    const std::uint32_t type = getU32(&in[OFF_TYPE]);
    if (type > static_cast<std::uint32_t>(ScalarType::Float32))
        return makeError("pyramid header: unknown scalar type");
    glm::ivec3 dims;
    for (int i = 0; i < 3; ++i) {
        const std::uint32_t d = getU32(&in[OFF_DIMS + 4 * i]);
        if (d < 1 || d > static_cast<std::uint32_t>(MAX_EDGE))
            return makeError("pyramid header: edge out of range");
        dims[i] = static_cast<int>(d);
    }
    const std::uint32_t brick = getU32(&in[OFF_BRICK]);
    const std::uint32_t apron = getU32(&in[OFF_APRON]);
    if (brick > 256 || apron > 4) return makeError("pyramid header: brick size out of range");
    auto geometry = PyramidGeometry::make(dims, static_cast<ScalarType>(type),
                                          static_cast<int>(brick), static_cast<int>(apron));
    if (!geometry) return makeError("pyramid header: " + geometry.message());
    PyramidHeader h;
    h.geometry = std::move(*geometry);
    if (getU32(&in[OFF_LEVELS]) != h.geometry.levels.size())
        return makeError("pyramid header: level count does not match the size");
    for (int i = 0; i < 3; ++i) h.spacing[i] = getF64(&in[OFF_SPACING + 8 * i]);
    h.indexOffset = getU64(&in[OFF_INDEX]);
    h.brickCount = getU64(&in[OFF_COUNT]);
    if (h.brickCount != h.geometry.brickCount())
        return makeError("pyramid header: brick count does not match the size");
    h.indexChecksum = getU64(&in[OFF_INDEX_SUM]);
    h.sourceFingerprint = getU64(&in[OFF_SOURCE]);
    return h;
}

void encodeRecord(const BrickRecord& r, std::byte* out) {
    putU64(out, r.offset);
    putU32(out + 8, r.bytes);
    putU32(out + 12, r.flags);
    putU64(out + 16, r.checksum);
    putU32(out + 24, static_cast<std::uint32_t>(r.min));
    putU32(out + 28, static_cast<std::uint32_t>(r.max));
}

BrickRecord decodeRecord(const std::byte* in) {
    BrickRecord r;
    r.offset = getU64(in);
    r.bytes = getU32(in + 8);
    r.flags = getU32(in + 12);
    r.checksum = getU64(in + 16);
    r.min = static_cast<std::int32_t>(getU32(in + 24));
    r.max = static_cast<std::int32_t>(getU32(in + 28));
    return r;
}

}  // namespace obscura
