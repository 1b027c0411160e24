#include "render/sat/DensitySatCpu.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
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

// The 2D summed-area table of `count` consecutive slices of w x h: along x
// (a running sum), then along y (adding the row below, still in cache).
// Unsigned arithmetic wraps modulo 2^32 like the GPU passes. `value`: what
// is summed for a texel (the texel itself, or its value map's entry).
template <typename Texel, typename Value>
void scanSlices(const Texel* source, const Value& value, std::uint32_t* table, std::size_t w,
                std::size_t h, std::size_t count) {
    for (std::size_t row = 0; row < count * h; ++row) {
        const Texel* in = source + row * w;
        std::uint32_t* out = table + row * w;
        std::uint32_t running = 0;
        for (std::size_t x = 0; x < w; ++x) {
            running += value(in[x]);
            out[x] = running;
        }
        if (row % h == 0) continue;
        const std::uint32_t* below = out - w;
        for (std::size_t x = 0; x < w; ++x) out[x] += below[x];
    }
}

}  // namespace

Status scanDensitySatOnCpu(const VolumeTexture& volume,
                           const std::function<GLuint()>& allocateTable,
                           const std::vector<std::uint32_t>* valueMap,
                           std::array<double, 4>& stepMs) {
    const glm::ivec3 d = volume.dims();
    const std::size_t w = static_cast<std::size_t>(d.x);
    const std::size_t h = static_cast<std::size_t>(d.y);
    const std::size_t slice = w * h;
    const std::size_t depth = static_cast<std::size_t>(d.z);
    const bool eightBit = volume.internalFormat() == GL_R8;
    if (!eightBit && volume.internalFormat() != GL_R16)
        return makeError("scanDensitySatOnCpu(): the scalar texture is neither R8 nor R16");
    if (valueMap != nullptr && valueMap->size() != (eightBit ? 256u : 65536u))
        return makeError("scanDensitySatOnCpu(): the value map has not one entry per texel value");
    const std::uint32_t* map = valueMap != nullptr ? valueMap->data() : nullptr;

    // The table streams through two chunk buffers of a few MiB that stay in
    // cache: S(z) = SAT2D(z) + S(z - 1) needs only the slice below. While
    // the threads scan chunk c, the GL thread uploads chunk c - 1 and reads
    // back the texels of chunk c + 1.
    const std::size_t threads = std::max<std::size_t>(std::thread::hardware_concurrency(), 1);
    const std::size_t chunk = std::min(
        depth, std::max(threads, (std::size_t{4} << 20) / (slice * sizeof(std::uint32_t))));
    std::vector<std::uint32_t> buffers[2] = {std::vector<std::uint32_t>(chunk * slice),
                                             std::vector<std::uint32_t>(chunk * slice)};
    // Unorm texels read back in their own type are the integers the GPU
    // pass recovers with round(t * qmax).
    std::vector<std::uint8_t> bytes(eightBit ? depth * slice : 0);
    std::vector<std::uint16_t> shorts(eightBit ? 0 : depth * slice);
    auto readBack = [&](std::size_t z0) {
        const std::size_t n = std::min(depth, z0 + chunk) - std::min(depth, z0);
        if (n == 0) return;
        const GLsizei bufSize = static_cast<GLsizei>(n * slice * (eightBit ? 1 : 2));
        void* pixels = eightBit ? static_cast<void*>(bytes.data() + z0 * slice)
                                : static_cast<void*>(shorts.data() + z0 * slice);
        glGetTextureSubImage(volume.texture().id(), 0, 0, 0, static_cast<GLint>(z0), d.x, d.y,
                             static_cast<GLsizei>(n), GL_RED,
                             eightBit ? GL_UNSIGNED_BYTE : GL_UNSIGNED_SHORT, bufSize, pixels);
    };
    GLuint table = 0;
    auto upload = [&](std::size_t c) {
        const std::size_t z0 = c * chunk;
        glTextureSubImage3D(table, 0, 0, 0, static_cast<GLint>(z0), d.x, d.y,
                            static_cast<GLsizei>(std::min(depth, z0 + chunk) - z0), GL_RED_INTEGER,
                            GL_UNSIGNED_INT, buffers[c % 2].data());
    };

    auto start = Clock::now();
    // Client memory on both ends, whatever a pass left bound.
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    glBindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    readBack(0);
    stepMs[0] = msSince(start);

    start = Clock::now();
    const std::size_t chunks = (depth + chunk - 1) / chunk;
    const std::uint32_t* previous = nullptr;  // the final slice below the chunk
    for (std::size_t c = 0; c < chunks; ++c) {
        const std::size_t z0 = c * chunk;
        const std::size_t n = std::min(depth, z0 + chunk) - z0;
        std::uint32_t* out = buffers[c % 2].data();
        parallelRanges(
            n,
            [&](std::size_t begin, std::size_t end) {
                auto scan = [&](const auto* texels) {
                    const auto* first = texels + (z0 + begin) * slice;
                    std::uint32_t* to = out + begin * slice;
                    if (map == nullptr)
                        scanSlices(
                            first, [](std::uint32_t t) { return t; }, to, w, h, end - begin);
                    else
                        scanSlices(
                            first, [map](std::uint32_t t) { return map[t]; }, to, w, h,
                            end - begin);
                };
                if (eightBit)
                    scan(bytes.data());
                else
                    scan(shorts.data());
            },
            [&] {
                if (c == 0)
                    table = allocateTable();
                else
                    upload(c - 1);
                readBack(z0 + chunk);
            });
        // z: each slice adds the final one below; threads split the plane.
        parallelRanges(
            slice,
            [&](std::size_t begin, std::size_t end) {
                for (std::size_t k = 0; k < n; ++k) {
                    const std::uint32_t* below = k == 0 ? previous : out + (k - 1) * slice;
                    if (below == nullptr) continue;
                    std::uint32_t* o = out + k * slice;
                    for (std::size_t i = begin; i < end; ++i) o[i] += below[i];
                }
            },
            [] {});
        previous = out + (n - 1) * slice;
    }
    stepMs[1] = msSince(start);

    start = Clock::now();
    upload(chunks - 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 4);
    glFinish();
    stepMs[2] = msSince(start);
    stepMs[3] = 0.0;
    return {};
}

}  // namespace obscura
