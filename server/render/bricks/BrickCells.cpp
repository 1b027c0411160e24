#include "render/bricks/BrickCells.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "bricked_page.glsl"
#include "obscura/gpu/GlAllocation.h"
#include "obscura/util/Check.h"
#include "render/ShaderBindings.h"

namespace obscura {

namespace {

constexpr int CELLS = BRICK_CELLS;
constexpr std::size_t CELLS3 = std::size_t{CELLS} * CELLS * CELLS;
static_assert(CELLS3 == 32 * BRICK_CELL_WORDS, "one bit per cell");

struct Span {
    int lo, hi;  // stored voxels, inclusive
};

// The stored voxels along one axis that trilinear samples in cell c read:
// cell c covers interior positions [interior c / CELLS, interior (c + 1) /
// CELLS] (texel units, voxel centres at i + 0.5, the apron before them),
// and a sample at u reads voxels floor(u + apron - 0.5) and the next one.
// One more each side, so a sample the shader assigns to a neighbouring
// cell by rounding is still covered.
std::array<Span, CELLS> cellSpans(int brickSize, int apron) {
    const double interior = brickSize - 2 * apron;
    std::array<Span, CELLS> spans{};
    for (int c = 0; c < CELLS; ++c) {
        const double from = interior * c / CELLS, to = interior * (c + 1) / CELLS;
        spans[static_cast<std::size_t>(c)] = {
            std::max(0, static_cast<int>(std::floor(from + apron - 0.5)) - 1),
            std::min(brickSize - 1, static_cast<int>(std::floor(to + apron - 0.5)) + 2)};
    }
    return spans;
}

template <typename T>
T voxelAt(const std::byte* data, std::size_t i) {
    T v;
    std::memcpy(&v, data + i * sizeof(T), sizeof(T));
    return v;
}

// Min and max of every cell, separably: rows along x, then y, then z.
template <typename T>
void cellMinMax(std::span<const std::byte> data, int n, const std::array<Span, CELLS>& spans,
                float* out) {
    const auto un = static_cast<std::size_t>(n);
    std::vector<float> rows(un * un * CELLS * 2);  // [z][y][cx]
    for (std::size_t zy = 0; zy < un * un; ++zy)
        for (int c = 0; c < CELLS; ++c) {
            const Span s = spans[static_cast<std::size_t>(c)];
            T lo = voxelAt<T>(data.data(), zy * un + static_cast<std::size_t>(s.lo)), hi = lo;
            for (int x = s.lo + 1; x <= s.hi; ++x) {
                const T v = voxelAt<T>(data.data(), zy * un + static_cast<std::size_t>(x));
                lo = std::min(lo, v);
                hi = std::max(hi, v);
            }
            float* r = &rows[(zy * CELLS + static_cast<std::size_t>(c)) * 2];
            r[0] = static_cast<float>(lo);
            r[1] = static_cast<float>(hi);
        }
    std::vector<float> planes(un * CELLS * CELLS * 2);  // [z][cy][cx]
    for (std::size_t z = 0; z < un; ++z)
        for (int cy = 0; cy < CELLS; ++cy)
            for (int cx = 0; cx < CELLS; ++cx) {
                const Span s = spans[static_cast<std::size_t>(cy)];
                float lo = 1e30f, hi = -1e30f;
                for (int y = s.lo; y <= s.hi; ++y) {
                    const float* r =
                        &rows[((z * un + static_cast<std::size_t>(y)) * CELLS + cx) * 2];
                    lo = std::min(lo, r[0]);
                    hi = std::max(hi, r[1]);
                }
                float* p = &planes[((z * CELLS + cy) * CELLS + cx) * 2];
                p[0] = lo;
                p[1] = hi;
            }
    for (int cz = 0; cz < CELLS; ++cz)
        for (int cyx = 0; cyx < CELLS * CELLS; ++cyx) {
            const Span s = spans[static_cast<std::size_t>(cz)];
            float lo = 1e30f, hi = -1e30f;
            for (int z = s.lo; z <= s.hi; ++z) {
                const float* p = &planes[(static_cast<std::size_t>(z) * CELLS * CELLS + cyx) * 2];
                lo = std::min(lo, p[0]);
                hi = std::max(hi, p[1]);
            }
            out[(cz * CELLS * CELLS + cyx) * 2] = lo;
            out[(cz * CELLS * CELLS + cyx) * 2 + 1] = hi;
        }
}

}  // namespace

Result<BrickCells> BrickCells::create(std::uint64_t brickCount, std::uint32_t slots,
                                      ScalarType type, int brickSize, int apron) {
    if (brickCount == 0 || brickCount > (std::uint64_t{1} << 32))
        return makeError("BrickCells::create(): " + std::to_string(brickCount) + " bricks");
    if (brickSize - 2 * apron < CELLS || apron < 0)
        return makeError("BrickCells::create(): bricks of " + std::to_string(brickSize) +
                         " voxels with an apron of " + std::to_string(apron));
    BrickCells cells;
    cells.mType = type;
    cells.mBrickSize = brickSize;
    cells.mApron = apron;
    cells.mBits.assign(brickCount * BRICK_CELL_WORDS, 0u);
    cells.mBuffer = createBuffer();
    clearGlErrors();
    glNamedBufferStorage(cells.mBuffer.id(), static_cast<GLsizeiptr>(cells.memoryBytes()),
                         cells.mBits.data(), GL_DYNAMIC_STORAGE_BIT);
    if (Status s = glAllocationStatus("BrickCells::create()", "the cell buffer"); !s)
        return s.error();
    cells.growSlots(slots);
    return cells;
}

void BrickCells::growSlots(std::uint32_t slots) {
    if (slots <= mBrickOf.size()) return;
    mBrickOf.resize(slots, NO_BRICK);
    mMinMax.resize(std::size_t{slots} * CELLS3 * 2, 0.0f);
}

void BrickCells::upload(std::uint32_t slot, std::uint64_t brick, std::span<const std::byte> data,
                        const TfVisibility& tf) {
    OBSCURA_CHECK_LT(slot, mBrickOf.size());
    OBSCURA_CHECK_LT(brick, mBits.size() / BRICK_CELL_WORDS);
    const std::size_t voxels = static_cast<std::size_t>(mBrickSize) * mBrickSize * mBrickSize;
    OBSCURA_CHECK_EQ(data.size(), voxels * bytesPerVoxel(mType));
    const auto spans = cellSpans(mBrickSize, mApron);
    float* out = &mMinMax[std::size_t{slot} * CELLS3 * 2];
    switch (mType) {
        case ScalarType::UInt8:
            cellMinMax<std::uint8_t>(data, mBrickSize, spans, out);
            break;
        case ScalarType::UInt16:
            cellMinMax<std::uint16_t>(data, mBrickSize, spans, out);
            break;
        case ScalarType::Int16:
            cellMinMax<std::int16_t>(data, mBrickSize, spans, out);
            break;
        case ScalarType::Float32:
            OBSCURA_CHECK(false);  // BrickAtlas refuses float bricks
            break;
    }
    mBrickOf[slot] = brick;
    classifySlot(slot, tf);
}

void BrickCells::evict(std::uint32_t slot) {
    OBSCURA_CHECK_LT(slot, mBrickOf.size());
    const std::uint64_t brick = mBrickOf[slot];
    if (brick == NO_BRICK) return;
    mBrickOf[slot] = NO_BRICK;
    std::fill_n(mBits.begin() + static_cast<std::ptrdiff_t>(brick * BRICK_CELL_WORDS),
                BRICK_CELL_WORDS, 0u);
    markDirty(brick);
}

void BrickCells::classify(const TfVisibility& tf) {
    for (std::uint32_t s = 0; s < mBrickOf.size(); ++s)
        if (mBrickOf[s] != NO_BRICK) classifySlot(s, tf);
}

void BrickCells::classifySlot(std::uint32_t slot, const TfVisibility& tf) {
    const float* mm = &mMinMax[std::size_t{slot} * CELLS3 * 2];
    std::uint32_t* bits = &mBits[mBrickOf[slot] * BRICK_CELL_WORDS];
    std::fill_n(bits, BRICK_CELL_WORDS, 0u);
    for (std::size_t c = 0; c < CELLS3; ++c)
        if (tf.empty(mm[2 * c], mm[2 * c + 1])) bits[c >> 5] |= 1u << (c & 31);
    markDirty(mBrickOf[slot]);
}

void BrickCells::markDirty(std::uint64_t brick) {
    mDirtyBegin = std::min<std::size_t>(mDirtyBegin, brick * BRICK_CELL_WORDS);
    mDirtyEnd = std::max<std::size_t>(mDirtyEnd, (brick + 1) * BRICK_CELL_WORDS);
}

void BrickCells::flush() {
    if (mDirtyBegin >= mDirtyEnd) return;
    glNamedBufferSubData(mBuffer.id(), static_cast<GLintptr>(mDirtyBegin * sizeof(std::uint32_t)),
                         static_cast<GLsizeiptr>((mDirtyEnd - mDirtyBegin) * sizeof(std::uint32_t)),
                         mBits.data() + mDirtyBegin);
    mDirtyBegin = ~std::size_t{0};
    mDirtyEnd = 0;
}

void BrickCells::bind() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_BRICK_CELLS, mBuffer.id());
}

void BrickCells::unbind() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_BRICK_CELLS, 0);
}

std::span<const std::uint32_t> BrickCells::bitsOf(std::uint64_t brick) const {
    return {mBits.data() + brick * BRICK_CELL_WORDS, BRICK_CELL_WORDS};
}

}  // namespace obscura
