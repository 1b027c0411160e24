#include "obscura/bricks/PyramidFile.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "obscura/util/ParallelRanges.h"

namespace obscura {
namespace {

struct DctxDeleter {
    void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

// A thread's buffers for reading bricks, kept from one read to the next:
// fresh ones per brick cost more than the decompression (a half-MiB buffer
// comes from mmap and is zeroed and faulted in page by page, a context
// allocates its window), most of a proxy's assembly at open.
struct BrickReadScratch {
    std::vector<std::byte> frame;   // the compressed frame (at most a brick's bound)
    std::vector<std::byte> planes;  // 16-bit bricks: the byte planes
    std::unique_ptr<ZSTD_DCtx, DctxDeleter> dctx;
};

constexpr std::size_t MAX_VERIFY_THREADS = 8;

BrickReadScratch& threadScratch() {
    thread_local BrickReadScratch scratch;
    return scratch;
}

std::pair<std::int32_t, std::int32_t> typeRange(ScalarType type) {
    switch (type) {
        case ScalarType::UInt8:
            return {0, 255};
        case ScalarType::UInt16:
            return {0, 65535};
        default:
            return {-32768, 32767};
    }
}

template <typename T>
void fill(std::span<std::byte> out, std::int32_t value) {
    const T v = static_cast<T>(value);
    auto* p = reinterpret_cast<T*>(out.data());
    std::fill(p, p + out.size() / sizeof(T), v);
}

Status checkRecord(const BrickRecord& r, const PyramidHeader& h, std::size_t brickBytes,
                   std::uint64_t index) {
    const auto [lo, hi] = typeRange(h.geometry.type);
    const std::string where = "pyramid index: brick " + std::to_string(index);
    if (r.min > r.max || r.min < lo || r.max > hi) return makeError(where + ": bad min/max");
    if (r.flags & ~BRICK_CONSTANT) return makeError(where + ": unknown flags");
    if (r.flags & BRICK_CONSTANT) {
        if (r.bytes != 0 || r.min != r.max) return makeError(where + ": bad constant brick");
        return {};
    }
    if (r.bytes == 0 || r.bytes > ZSTD_compressBound(brickBytes))
        return makeError(where + ": frame size out of range");
    if (r.offset < PYRAMID_HEADER_BYTES || r.offset > h.indexOffset ||
        r.bytes > h.indexOffset - r.offset)
        return makeError(where + ": frame outside the data area");
    return {};
}

}  // namespace

PyramidFile::~PyramidFile() {
    if (mFd >= 0) ::close(mFd);
}

PyramidFile::PyramidFile(PyramidFile&& other) noexcept {
    *this = std::move(other);
}

PyramidFile& PyramidFile::operator=(PyramidFile&& other) noexcept {
    if (this == &other) return *this;
    if (mFd >= 0) ::close(mFd);
    mFd = std::exchange(other.mFd, -1);
    mHeader = std::move(other.mHeader);
    mRecords = std::move(other.mRecords);
    return *this;
}

Status PyramidFile::readAt(std::uint64_t offset, std::span<std::byte> out) const {
    std::size_t done = 0;
    while (done < out.size()) {
        const ssize_t n =
            ::pread(mFd, out.data() + done, out.size() - done, static_cast<off_t>(offset + done));
        if (n <= 0) return makeError("PyramidFile: read failed (truncated file?)");
        done += static_cast<std::size_t>(n);
    }
    return {};
}

Result<PyramidFile> PyramidFile::open(const std::filesystem::path& path, bool verifyBricks) {
    PyramidFile file;
    file.mFd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (file.mFd < 0) return makeError("PyramidFile::open(): cannot open " + path.string());
    struct stat st {};
    if (::fstat(file.mFd, &st) != 0 || !S_ISREG(st.st_mode))
        return makeError("PyramidFile::open(): " + path.string() + " is not a file");
    const auto fileBytes = static_cast<std::uint64_t>(st.st_size);
    std::array<std::byte, PYRAMID_HEADER_BYTES> head{};
    if (fileBytes < head.size()) return makeError("PyramidFile::open(): truncated header");
    if (Status s = file.readAt(0, head); !s) return s.error();
    auto header = decodeHeader(head);
    if (!header) return makeError("PyramidFile::open(): " + header.message());
    file.mHeader = std::move(*header);
    const PyramidHeader& h = file.mHeader;
    // The index fills the file's end exactly: a truncated file, or one with
    // bytes appended, fails here before the index is allocated.
    if (h.indexOffset < PYRAMID_HEADER_BYTES || h.indexOffset > fileBytes ||
        (fileBytes - h.indexOffset) / BRICK_RECORD_BYTES != h.brickCount ||
        (fileBytes - h.indexOffset) % BRICK_RECORD_BYTES != 0)
        return makeError(
            "PyramidFile::open(): the file size does not match its index "
            "(truncated?)");
    std::vector<std::byte> index(static_cast<std::size_t>(h.brickCount) * BRICK_RECORD_BYTES);
    if (Status s = file.readAt(h.indexOffset, index); !s) return s.error();
    if (pyramidChecksum(index) != h.indexChecksum)
        return makeError("PyramidFile::open(): index checksum mismatch");
    file.mRecords.resize(static_cast<std::size_t>(h.brickCount));
    const std::size_t brickBytes = file.geometry().brickBytes();
    for (std::uint64_t i = 0; i < h.brickCount; ++i) {
        file.mRecords[i] = decodeRecord(index.data() + i * BRICK_RECORD_BYTES);
        if (Status s = checkRecord(file.mRecords[i], h, brickBytes, i); !s) return s.error();
    }
    if (verifyBricks)
        if (Status s = file.verifyEveryBrick(); !s) return s.error();
    return file;
}

// On several threads: a 1.5 GiB volume's file took 150 ms on one.
Status PyramidFile::verifyEveryBrick() const {
    FirstFailure failure;
    parallelRanges(mRecords.size(), MAX_VERIFY_THREADS, [&](std::size_t begin, std::size_t end) {
        try {
            std::vector<std::byte> frame;
            for (std::size_t i = begin; i < end && !failure.failed(); ++i) {
                const BrickRecord& r = mRecords[i];
                if (r.flags & BRICK_CONSTANT) continue;
                frame.resize(r.bytes);  // bounded by checkRecord
                if (Status s = readAt(r.offset, frame); !s) return failure.set(std::move(s));
                if (pyramidChecksum(frame) != r.checksum)
                    return failure.set(makeError("PyramidFile::open(): brick " + std::to_string(i) +
                                                 " checksum mismatch"));
            }
        } catch (const std::bad_alloc&) {
            failure.set(makeError("PyramidFile::open(): out of memory"));
        }
    });
    return failure.take();
}

Status PyramidFile::readBrick(std::uint64_t index, std::span<std::byte> out) const {
    if (index >= mRecords.size()) return makeError("PyramidFile::readBrick(): no such brick");
    const std::size_t brickBytes = geometry().brickBytes();
    if (out.size() != brickBytes)
        return makeError("PyramidFile::readBrick(): the buffer is not one brick");
    const BrickRecord& r = mRecords[index];
    if (r.flags & BRICK_CONSTANT) {
        if (geometry().type == ScalarType::UInt8)
            fill<std::uint8_t>(out, r.min);
        else if (geometry().type == ScalarType::UInt16)
            fill<std::uint16_t>(out, r.min);
        else
            fill<std::int16_t>(out, r.min);
        return {};
    }
    BrickReadScratch& scratch = threadScratch();
    if (!scratch.dctx) scratch.dctx.reset(ZSTD_createDCtx());
    if (!scratch.dctx) return makeError("PyramidFile::readBrick(): out of memory");
    if (scratch.frame.size() < r.bytes) scratch.frame.resize(r.bytes);  // bounded by checkRecord
    const std::span<std::byte> frame = std::span(scratch.frame).first(r.bytes);
    if (Status s = readAt(r.offset, frame); !s) return s;
    if (pyramidChecksum(frame) != r.checksum)
        return makeError("PyramidFile::readBrick(): brick " + std::to_string(index) +
                         " checksum mismatch");
    const bool planar = bytesPerVoxel(geometry().type) == 2;
    if (planar && scratch.planes.size() != brickBytes) scratch.planes.resize(brickBytes);
    const std::span<std::byte> target = planar ? std::span<std::byte>(scratch.planes) : out;
    const std::size_t n = ZSTD_decompressDCtx(scratch.dctx.get(), target.data(), target.size(),
                                              frame.data(), frame.size());
    if (ZSTD_isError(n) || n != brickBytes)
        return makeError("PyramidFile::readBrick(): brick " + std::to_string(index) +
                         " does not decompress to one brick");
    if (planar) joinBytePlanes(scratch.planes, out);
    return {};
}

}  // namespace obscura
