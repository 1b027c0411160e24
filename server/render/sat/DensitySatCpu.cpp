#include "render/sat/DensitySatCpu.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

namespace obscura {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// Runs body(begin, end) over [0, count), one contiguous range per hardware
// thread, on worker threads, while the calling thread (the GL thread) runs
// alongside(): GL work that overlaps the scan.
template <typename Body, typename Alongside>
void parallelRanges(std::size_t count, const Body& body, const Alongside& alongside) {
    const std::size_t threads = std::clamp<std::size_t>(std::thread::hardware_concurrency(), 1,
                                                        std::max<std::size_t>(count, 1));
    std::vector<std::thread> workers;
    const std::size_t chunk = (count + threads - 1) / threads;
    for (std::size_t t = 0; t < threads; ++t) {
        const std::size_t begin = std::min(count, t * chunk);
        const std::size_t end = std::min(count, begin + chunk);
        workers.emplace_back([&body, begin, end] { body(begin, end); });
    }
    alongside();
    for (std::thread& w : workers) w.join();
}

// The 2D summed-area table of each slice in [zBegin, zEnd): along x (a
// running sum), then along y (adding the row below, which is still in
// cache). Unsigned arithmetic wraps modulo 2^32 like the GPU passes.
template <typename Texel>
void scanSlices(const Texel* source, std::uint32_t* table, glm::ivec3 d, std::size_t zBegin,
                std::size_t zEnd) {
    const std::size_t w = static_cast<std::size_t>(d.x);
    const std::size_t h = static_cast<std::size_t>(d.y);
    for (std::size_t z = zBegin; z < zEnd; ++z)
        for (std::size_t y = 0; y < h; ++y) {
            const Texel* in = source + (z * h + y) * w;
            std::uint32_t* out = table + (z * h + y) * w;
            std::uint32_t running = 0;
            for (std::size_t x = 0; x < w; ++x) {
                running += in[x];
                out[x] = running;
            }
            if (y == 0) continue;
            const std::uint32_t* below = out - w;
            for (std::size_t x = 0; x < w; ++x) out[x] += below[x];
        }
}

}  // namespace

Status scanDensitySatOnCpu(const VolumeTexture& volume,
                           const std::function<GLuint()>& allocateTable,
                           std::array<double, 4>& stepMs) {
    const glm::ivec3 d = volume.dims();
    const std::size_t slice = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y);
    const std::size_t depth = static_cast<std::size_t>(d.z);
    const std::size_t count = slice * depth;
    const bool eightBit = volume.internalFormat() == GL_R8;
    if (!eightBit && volume.internalFormat() != GL_R16)
        return makeError("scanDensitySatOnCpu(): the scalar texture is neither R8 nor R16");

    // Unorm texels read back in their own type are the integers the GPU
    // pass recovers with round(t * qmax).
    auto start = Clock::now();
    std::vector<std::uint8_t> bytes;
    std::vector<std::uint16_t> shorts;
    // Client memory on both ends, whatever a pass left bound.
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    if (eightBit) {
        bytes.resize(count);
        glGetTextureImage(volume.texture().id(), 0, GL_RED, GL_UNSIGNED_BYTE,
                          static_cast<GLsizei>(count), bytes.data());
    } else {
        shorts.resize(count);
        glGetTextureImage(volume.texture().id(), 0, GL_RED, GL_UNSIGNED_SHORT,
                          static_cast<GLsizei>(count * 2), shorts.data());
    }
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    stepMs[0] = msSince(start);

    // x and y per slice; meanwhile the GL thread allocates the table
    // (llvmpipe clears the 4 B/voxel storage, ~60 ms for 256^3).
    start = Clock::now();
    // Not value-initialised: the scans write every entry, and zeroing 4 B
    // per voxel first would touch the memory twice.
    const std::unique_ptr<std::uint32_t[]> storage(new std::uint32_t[count]);
    std::uint32_t* const sums = storage.get();
    GLuint table = 0;
    parallelRanges(
        depth,
        [&](std::size_t begin, std::size_t end) {
            if (eightBit)
                scanSlices(bytes.data(), sums, d, begin, end);
            else
                scanSlices(shorts.data(), sums, d, begin, end);
        },
        [&] { table = allocateTable(); });
    stepMs[1] = msSince(start);

    // z in chunks of slices: each slice adds the finished slice below
    // (threads split the slice plane) while the GL thread uploads the
    // previous chunk, which is final.
    start = Clock::now();
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    constexpr std::size_t CHUNK = 16;
    auto upload = [&](std::size_t z0, std::size_t z1) {
        if (z1 > z0)
            glTextureSubImage3D(table, 0, 0, 0, static_cast<GLint>(z0), d.x, d.y,
                                static_cast<GLsizei>(z1 - z0), GL_RED_INTEGER, GL_UNSIGNED_INT,
                                sums + z0 * slice);
    };
    std::size_t uploaded = 0;
    for (std::size_t z0 = 0; z0 < depth; z0 += CHUNK) {
        const std::size_t z1 = std::min(depth, z0 + CHUNK);
        parallelRanges(
            slice,
            [&](std::size_t begin, std::size_t end) {
                for (std::size_t z = std::max<std::size_t>(z0, 1); z < z1; ++z) {
                    std::uint32_t* out = sums + z * slice;
                    const std::uint32_t* below = out - slice;
                    for (std::size_t i = begin; i < end; ++i) out[i] += below[i];
                }
            },
            [&] { upload(uploaded, z0); });
        uploaded = z0;
    }
    stepMs[2] = msSince(start);

    start = Clock::now();
    upload(uploaded, depth);
    glFinish();
    stepMs[3] = msSince(start);
    return {};
}

}  // namespace obscura
