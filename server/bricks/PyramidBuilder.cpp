#include "obscura/bricks/PyramidBuilder.h"

#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "obscura/bricks/PyramidFormat.h"

namespace obscura {
namespace {

constexpr int BRICKS_PER_CHUNK = 64;  // bounds the compressed bytes held at once

struct CctxDeleter {
    void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
using Cctx = std::unique_ptr<ZSTD_CCtx, CctxDeleter>;

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// Slices of one level: the mapped source for level 0, a temporary file for
// the others. As bytes: a NRRD header of odd length leaves level 0's 16-bit
// voxels at odd addresses in the mapping, so voxels are loaded by memcpy
// (one unaligned load on x86), never through a T*.
struct LevelSource {
    const MappedVolumeFile* file;
    const std::byte* slice(int z) const { return file->slice(z); }
};

template <typename T>
T voxelAt(const std::byte* slice, std::size_t index) {
    T value;
    std::memcpy(&value, slice + index * sizeof(T), sizeof(T));
    return value;
}

struct EncodedBrick {
    BrickRecord record;
    std::vector<std::byte> frame;
    bool failed = false;
};

// Copies brick `brick` of a level (apron included, border voxels repeated)
// into `out` and returns its min and max.
template <typename T>
std::pair<std::int32_t, std::int32_t> gatherBrick(const LevelSource& src, glm::ivec3 dims,
                                                  const PyramidGeometry& g, glm::ivec3 brick,
                                                  T* out) {
    const int b = g.brickSize;
    const glm::ivec3 origin = g.brickOrigin(brick);
    const bool xInside = origin.x >= 0 && origin.x + b <= dims.x;
    for (int k = 0; k < b; ++k) {
        const std::byte* s = src.slice(std::clamp(origin.z + k, 0, dims.z - 1));
        for (int j = 0; j < b; ++j) {
            const std::byte* row =
                s + static_cast<std::size_t>(std::clamp(origin.y + j, 0, dims.y - 1)) *
                        static_cast<std::size_t>(dims.x) * sizeof(T);
            T* dst = out + (static_cast<std::size_t>(k) * b + static_cast<std::size_t>(j)) * b;
            if (xInside) {
                std::memcpy(dst, row + static_cast<std::size_t>(origin.x) * sizeof(T),
                            sizeof(T) * static_cast<std::size_t>(b));
            } else {
                for (int i = 0; i < b; ++i)
                    dst[i] = voxelAt<T>(
                        row, static_cast<std::size_t>(std::clamp(origin.x + i, 0, dims.x - 1)));
            }
        }
    }
    T lo = out[0];
    T hi = out[0];
    const std::size_t voxels = g.brickVoxels();  // out of line: not in the loop condition
    for (std::size_t i = 0; i < voxels; ++i) {
        lo = std::min(lo, out[i]);
        hi = std::max(hi, out[i]);
    }
    return {static_cast<std::int32_t>(lo), static_cast<std::int32_t>(hi)};
}

template <typename T>
void encodeBrick(const LevelSource& src, glm::ivec3 dims, const PyramidGeometry& g,
                 glm::ivec3 brick, ZSTD_CCtx* cctx, int level, std::vector<std::byte>& scratch,
                 std::vector<std::byte>& planes, std::vector<std::byte>& compressed,
                 EncodedBrick& out) {
    scratch.resize(g.brickBytes());
    auto* voxels = reinterpret_cast<T*>(scratch.data());
    const auto [lo, hi] = gatherBrick<T>(src, dims, g, brick, voxels);
    out.record.min = lo;
    out.record.max = hi;
    out.frame.clear();
    if (lo == hi) {
        out.record.flags = BRICK_CONSTANT;
        return;
    }
    const std::vector<std::byte>* input = &scratch;
    if constexpr (sizeof(T) == 2) {
        splitBytePlanes(scratch, planes);
        input = &planes;
    }
    // The worker's bound-sized buffer is kept across bricks: zero-filling a
    // fresh half-megabyte frame per brick led the profile.
    if (compressed.size() < ZSTD_compressBound(input->size()))
        compressed.resize(ZSTD_compressBound(input->size()));
    const std::size_t n = ZSTD_compressCCtx(cctx, compressed.data(), compressed.size(),
                                            input->data(), input->size(), level);
    if (ZSTD_isError(n)) {
        out.failed = true;
        return;
    }
    out.frame.assign(compressed.begin(), compressed.begin() + static_cast<std::ptrdiff_t>(n));
    out.record.bytes = static_cast<std::uint32_t>(n);
    out.record.checksum = pyramidChecksum(out.frame);
}

// One slice of the next level: the 2x2x2 box mean of slices 2k and 2k+1
// (the last repeated where the edge is odd), rows split over workers.
template <typename T>
void downsampleSlice(const LevelSource& src, glm::ivec3 dims, int k, glm::ivec3 next, T* out,
                     int rowBegin, int rowEnd) {
    const std::byte* a = src.slice(std::min(2 * k, dims.z - 1));
    const std::byte* b = src.slice(std::min(2 * k + 1, dims.z - 1));
    const auto dx = static_cast<std::size_t>(dims.x);
    for (int y = rowBegin; y < rowEnd; ++y) {
        const std::size_t y0 = static_cast<std::size_t>(std::min(2 * y, dims.y - 1)) * dx;
        const std::size_t y1 = static_cast<std::size_t>(std::min(2 * y + 1, dims.y - 1)) * dx;
        T* row = out + static_cast<std::size_t>(y) * static_cast<std::size_t>(next.x);
        for (int x = 0; x < next.x; ++x) {
            const auto x0 = static_cast<std::size_t>(std::min(2 * x, dims.x - 1));
            const auto x1 = static_cast<std::size_t>(std::min(2 * x + 1, dims.x - 1));
            std::int64_t sum = 0;
            for (const std::byte* slice : {a, b})
                sum += std::int64_t{voxelAt<T>(slice, y0 + x0)} + voxelAt<T>(slice, y0 + x1) +
                       voxelAt<T>(slice, y1 + x0) + voxelAt<T>(slice, y1 + x1);
            row[x] = static_cast<T>((sum + 4) >> 3);  // round half up (floor for negatives)
        }
    }
}

// Runs fn(worker) on `threads` threads (the caller's among them) and
// reports whether all finished without an exception.
template <typename Fn>
bool parallel(int threads, const Fn& fn) {
    std::atomic<bool> ok{true};
    auto guarded = [&](int worker) {
        try {
            fn(worker);
        } catch (...) {
            ok = false;
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(guarded, t);
    guarded(0);
    for (std::thread& t : pool) t.join();
    return ok;
}

class Builder {
  public:
    Builder(const PyramidGeometry& g, const PyramidBuildOptions& o, std::FILE* out)
        : mGeometry(g), mOptions(o), mOut(out) {
        mThreads = std::clamp(o.threads, 1, 64);
        for (int t = 0; t < mThreads; ++t) mContexts.emplace_back(ZSTD_createCCtx());
        mScratch.resize(static_cast<std::size_t>(mThreads));
        mPlanes.resize(static_cast<std::size_t>(mThreads));
        mCompressed.resize(static_cast<std::size_t>(mThreads));
        for (const PyramidLevel& l : g.levels)
            mTotalVoxels += static_cast<double>(l.dims.x) * l.dims.y * l.dims.z;
    }

    // Bricks level `level` from `src`; writes the next level's slices to
    // `next` (null for the last level).
    Status level(int level, const LevelSource& src, std::FILE* next) {
        switch (mGeometry.type) {
            case ScalarType::UInt8:
                return levelOf<std::uint8_t>(level, src, next);
            case ScalarType::UInt16:
                return levelOf<std::uint16_t>(level, src, next);
            default:
                return levelOf<std::int16_t>(level, src, next);
        }
    }
    std::vector<BrickRecord>& records() { return mRecords; }
    std::uint64_t offset() const { return mOffset; }
    std::uint64_t constantBricks() const { return mConstant; }

  private:
    bool cancelled() const { return mOptions.cancel != nullptr && mOptions.cancel->cancelled(); }

    template <typename T>
    Status levelOf(int level, const LevelSource& src, std::FILE* next) {
        const PyramidLevel& l = mGeometry.levels[static_cast<std::size_t>(level)];
        const int inner = mGeometry.interior();
        const glm::ivec3 nextDims = next != nullptr
                                        ? mGeometry.levels[static_cast<std::size_t>(level) + 1].dims
                                        : glm::ivec3(0);
        std::vector<T> nextSlice(static_cast<std::size_t>(nextDims.x) *
                                 static_cast<std::size_t>(nextDims.y));
        const int slabBricks = l.bricks.x * l.bricks.y;
        std::vector<EncodedBrick> chunk(BRICKS_PER_CHUNK);
        for (int bz = 0; bz < l.bricks.z; ++bz) {
            for (int first = 0; first < slabBricks; first += BRICKS_PER_CHUNK) {
                if (cancelled()) return makeError("buildPyramid(): cancelled");
                const int count = std::min(BRICKS_PER_CHUNK, slabBricks - first);
                const bool ok = parallel(mThreads, [&](int worker) {
                    for (int i = worker; i < count; i += mThreads) {
                        const int b = first + i;
                        EncodedBrick& slot = chunk[static_cast<std::size_t>(i)];
                        slot.record = {};
                        slot.failed = false;
                        encodeBrick<T>(src, l.dims, mGeometry, {b % l.bricks.x, b / l.bricks.x, bz},
                                       mContexts[static_cast<std::size_t>(worker)].get(),
                                       mOptions.compressionLevel,
                                       mScratch[static_cast<std::size_t>(worker)],
                                       mPlanes[static_cast<std::size_t>(worker)],
                                       mCompressed[static_cast<std::size_t>(worker)],
                                       chunk[static_cast<std::size_t>(i)]);
                    }
                });
                if (!ok) return makeError("buildPyramid(): out of memory while compressing");
                for (int i = 0; i < count; ++i)
                    if (Status s = writeBrick(chunk[static_cast<std::size_t>(i)]); !s) return s;
            }
            // The slab's slices, halved into the next level.
            const int z0 = bz * inner;
            const int z1 = std::min(z0 + inner, l.dims.z);
            if (next != nullptr) {
                for (int k = z0 / 2; k < std::min((z1 + 1) / 2, nextDims.z); ++k) {
                    const bool ok = parallel(mThreads, [&](int worker) {
                        const int rows = (nextDims.y + mThreads - 1) / mThreads;
                        downsampleSlice<T>(src, l.dims, k, nextDims, nextSlice.data(),
                                           std::min(worker * rows, nextDims.y),
                                           std::min((worker + 1) * rows, nextDims.y));
                    });
                    if (!ok) return makeError("buildPyramid(): filtering failed");
                    if (std::fwrite(nextSlice.data(), sizeof(T), nextSlice.size(), next) !=
                        nextSlice.size())
                        return makeError("buildPyramid(): cannot write a level (disk full?)");
                }
            }
            // Slices before this slab's apron are done with.
            src.file->release(0, z0 - mGeometry.apron);
            mDoneVoxels += static_cast<double>(l.dims.x) * l.dims.y * (z1 - z0);
            if (mOptions.progress) mOptions.progress(mDoneVoxels / mTotalVoxels);
        }
        return {};
    }

    Status writeBrick(EncodedBrick& brick) {
        if (brick.failed) return makeError("buildPyramid(): zstd compression failed");
        if (!brick.frame.empty()) {
            brick.record.offset = mOffset;
            if (std::fwrite(brick.frame.data(), 1, brick.frame.size(), mOut) != brick.frame.size())
                return makeError("buildPyramid(): write failed (disk full?)");
            mOffset += brick.frame.size();
        } else {
            ++mConstant;
        }
        mRecords.push_back(brick.record);
        return {};
    }

    const PyramidGeometry& mGeometry;
    const PyramidBuildOptions& mOptions;
    std::FILE* mOut;
    int mThreads = 1;
    std::vector<Cctx> mContexts;
    std::vector<std::vector<std::byte>> mScratch;
    std::vector<std::vector<std::byte>> mPlanes;
    std::vector<std::vector<std::byte>> mCompressed;
    std::vector<BrickRecord> mRecords;
    std::uint64_t mOffset = PYRAMID_HEADER_BYTES;
    std::uint64_t mConstant = 0;
    double mTotalVoxels = 0.0;
    double mDoneVoxels = 0.0;
};

std::filesystem::path levelPath(const std::filesystem::path& output, int level) {
    return output.string() + ".level" + std::to_string(level) + ".tmp";
}

Status writeIndexAndHeader(std::FILE* out, const PyramidGeometry& g,
                           const PyramidBuildOptions& options, std::uint64_t fingerprint,
                           std::uint64_t indexOffset, const std::vector<BrickRecord>& records) {
    std::vector<std::byte> index(records.size() * BRICK_RECORD_BYTES);
    for (std::size_t i = 0; i < records.size(); ++i)
        encodeRecord(records[i], index.data() + i * BRICK_RECORD_BYTES);
    if (std::fwrite(index.data(), 1, index.size(), out) != index.size())
        return makeError("buildPyramid(): cannot write the index (disk full?)");
    PyramidHeader header;
    header.geometry = g;
    header.spacing = options.spacing;
    header.indexOffset = indexOffset;
    header.brickCount = records.size();
    header.indexChecksum = pyramidChecksum(index);
    header.sourceFingerprint = fingerprint;
    const auto bytes = encodeHeader(header);
    if (std::fseek(out, 0, SEEK_SET) != 0 ||
        std::fwrite(bytes.data(), 1, bytes.size(), out) != bytes.size() || std::fflush(out) != 0)
        return makeError("buildPyramid(): cannot write the header");
    return {};
}

Result<PyramidBuildStats> build(const MappedVolumeFile& source, const std::filesystem::path& output,
                                const PyramidBuildOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    auto geometry =
        PyramidGeometry::make(source.dims(), source.type(), options.brickSize, options.apron);
    if (!geometry) return geometry.error();
    const std::filesystem::path part = output.string() + ".part";
    File out(std::fopen(part.c_str(), "wb"));
    if (!out) return makeError("buildPyramid(): cannot write " + part.string());
    const std::array<std::byte, PYRAMID_HEADER_BYTES> placeholder{};
    if (std::fwrite(placeholder.data(), 1, placeholder.size(), out.get()) != placeholder.size())
        return makeError("buildPyramid(): cannot write " + part.string());
    Builder builder(*geometry, options, out.get());
    MappedVolumeFile current;  // the temporary file of the level being bricked
    const int levels = static_cast<int>(geometry->levels.size());
    for (int level = 0; level < levels; ++level) {
        const bool last = level + 1 == levels;
        File next;
        if (!last) {
            next.reset(std::fopen(levelPath(output, level + 1).c_str(), "wb"));
            if (!next) return makeError("buildPyramid(): cannot write a temporary level file");
        }
        const LevelSource src{level == 0 ? &source : &current};
        if (Status s = builder.level(level, src, next.get()); !s) return s.error();
        if (last) break;
        if (std::fclose(next.release()) != 0)
            return makeError("buildPyramid(): cannot write a temporary level file");
        auto mapped = MappedVolumeFile::openRaw(
            levelPath(output, level + 1),
            geometry->levels[static_cast<std::size_t>(level) + 1].dims, source.type());
        if (!mapped) return mapped.error();
        current = std::move(*mapped);
        std::error_code ec;
        std::filesystem::remove(levelPath(output, level), ec);  // mapped ones stay readable
    }
    if (Status s = writeIndexAndHeader(out.get(), *geometry, options, source.fingerprint(),
                                       builder.offset(), builder.records());
        !s)
        return s.error();
    if (std::fclose(out.release()) != 0) return makeError("buildPyramid(): cannot close the file");
    std::error_code ec;
    std::filesystem::rename(part, output, ec);
    if (ec) return makeError("buildPyramid(): rename: " + ec.message());
    PyramidBuildStats stats;
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats.inputBytes = source.dataBytes();
    stats.outputBytes = builder.offset() + builder.records().size() * BRICK_RECORD_BYTES;
    stats.bricks = builder.records().size();
    stats.constantBricks = builder.constantBricks();
    stats.levels = levels;
    return stats;
}

}  // namespace

Result<PyramidBuildStats> buildPyramid(const MappedVolumeFile& source,
                                       const std::filesystem::path& output,
                                       const PyramidBuildOptions& options) {
    Result<PyramidBuildStats> result = makeError("buildPyramid(): failed");
    try {
        result = build(source, output, options);
    } catch (const std::exception& e) {
        result = makeError(std::string("buildPyramid(): ") + e.what());
    }
    // Temporary files go whatever happened; the output only when it failed.
    std::error_code ec;
    for (int level = 0; level <= MAX_PYRAMID_LEVELS; ++level)
        std::filesystem::remove(levelPath(output, level), ec);
    if (!result) std::filesystem::remove(output.string() + ".part", ec);
    return result;
}

}  // namespace obscura
