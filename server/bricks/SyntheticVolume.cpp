#include "obscura/bricks/SyntheticVolume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>

namespace obscura {
namespace {

// splitmix64: a cheap, well-mixed hash of the voxel index.
std::uint64_t mix(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

// Smooth modulation along one axis: a few sinusoids per edge, one table per
// axis so no trigonometry runs per voxel.
std::vector<float> axisWave(int n, double periods, double phase) {
    std::vector<float> table(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
        table[static_cast<std::size_t>(i)] = static_cast<float>(
            std::sin(2.0 * std::numbers::pi * (periods * i / std::max(n, 1) + phase)));
    return table;
}

// The value in [0, 1] at normalised radius r (1: the outer shell's surface)
// and distance c from the cylinder's axis, before noise.
float shellValue(float r, float c) {
    if (r > 1.0f) return 0.0f;
    if (c < 0.06f) return 0.85f;                    // the cylinder
    if (r < 0.15f) return 1.0f;                     // the core
    if (std::fabs(r - 0.35f) < 0.03f) return 0.7f;  // inner shell
    if (std::fabs(r - 0.6f) < 0.04f) return 0.55f;  // middle shell
    if (r > 0.92f) return 0.4f;                     // outer shell (skin)
    return 0.12f + 0.06f * (1.0f - r);              // soft tissue between
}

}  // namespace

void syntheticSlice(const SyntheticVolumeSpec& spec, int z, std::span<std::byte> out) {
    const glm::ivec3 d = spec.dims;
    const double maxValue = spec.type == ScalarType::UInt8 ? 255.0 : 4095.0;  // 12-bit CT-like
    // Tables are cheap next to a slice (d.x + d.y floats): rebuilt per call.
    const std::vector<float> waveX = axisWave(d.x, 3.0, 0.1);
    const std::vector<float> waveY = axisWave(d.y, 2.0, 0.3);
    const float waveZ = axisWave(d.z, 4.0, 0.7)[static_cast<std::size_t>(z)];
    const float cz = (static_cast<float>(z) + 0.5f) / static_cast<float>(d.z) * 2.0f - 1.0f;
    const std::size_t bytes = bytesPerVoxel(spec.type);
    for (int y = 0; y < d.y; ++y) {
        const float cy = (static_cast<float>(y) + 0.5f) / static_cast<float>(d.y) * 2.0f - 1.0f;
        const std::size_t row = static_cast<std::size_t>(y) * static_cast<std::size_t>(d.x);
        for (int x = 0; x < d.x; ++x) {
            const float cx = (static_cast<float>(x) + 0.5f) / static_cast<float>(d.x) * 2.0f - 1.0f;
            const float r = std::sqrt(cx * cx + cy * cy + cz * cz);
            const float c =
                std::sqrt(cy * cy + cz * cz) + 0.02f * waveX[static_cast<std::size_t>(x)];
            float v = shellValue(r, c);
            if (v > 0.0f) {
                const std::uint64_t index =
                    (static_cast<std::uint64_t>(z) * static_cast<std::uint64_t>(d.y) +
                     static_cast<std::uint64_t>(y)) *
                        static_cast<std::uint64_t>(d.x) +
                    static_cast<std::uint64_t>(x);
                const float noise =
                    static_cast<float>(mix(index ^ (spec.seed * 0x632be59bd9b4e019ull)) >> 40) /
                        static_cast<float>(1u << 24) -
                    0.5f;
                const float smooth =
                    waveX[static_cast<std::size_t>(x)] * waveY[static_cast<std::size_t>(y)] * waveZ;
                v = std::clamp(v + 0.04f * smooth + 0.03f * noise, 1.0f / 4095.0f, 1.0f);
            }
            const auto q = static_cast<std::uint16_t>(std::lround(v * maxValue));
            std::byte* dst = out.data() + (row + static_cast<std::size_t>(x)) * bytes;
            dst[0] = static_cast<std::byte>(q & 0xff);
            if (bytes == 2) dst[1] = static_cast<std::byte>(q >> 8);
        }
    }
}

Volume syntheticVolume(const SyntheticVolumeSpec& spec) {
    Volume volume(spec.dims, spec.type);
    volume.name = "synthetic";
    volume.modality = "synthetic";
    const std::size_t sliceBytes = static_cast<std::size_t>(spec.dims.x) *
                                   static_cast<std::size_t>(spec.dims.y) * bytesPerVoxel(spec.type);
    for (int z = 0; z < spec.dims.z; ++z)
        syntheticSlice(
            spec, z,
            std::span(volume.voxels).subspan(static_cast<std::size_t>(z) * sliceBytes, sliceBytes));
    return volume;
}

std::string nrrdHeader(glm::ivec3 dims, ScalarType type) {
    char buffer[256];
    std::snprintf(buffer, sizeof buffer,
                  "NRRD0004\ntype: %s\ndimension: 3\nsizes: %d %d %d\nspacings: 1 1 1\n"
                  "encoding: raw\nendian: little\n\n",
                  type == ScalarType::UInt8 ? "uint8" : "uint16", dims.x, dims.y, dims.z);
    return buffer;
}

Status writeSyntheticVolume(const SyntheticVolumeSpec& spec, const std::filesystem::path& path,
                            VolumeFileFormat format, const std::function<void(double)>& progress,
                            const CancelToken* cancel) {
    if (spec.type != ScalarType::UInt8 && spec.type != ScalarType::UInt16)
        return makeError("writeSyntheticVolume(): only uint8 and uint16 volumes");
    if (spec.dims.x < 1 || spec.dims.y < 1 || spec.dims.z < 1 || spec.dims.x > 65536 ||
        spec.dims.y > 65536 || spec.dims.z > 65536)
        return makeError("writeSyntheticVolume(): dims must be 1..65536");
    const std::filesystem::path part = path.string() + ".part";
    std::ofstream out(part, std::ios::binary | std::ios::trunc);
    if (!out) return makeError("writeSyntheticVolume(): cannot write " + part.string());
    if (format == VolumeFileFormat::Nrrd) out << nrrdHeader(spec.dims, spec.type);
    std::vector<std::byte> slice(static_cast<std::size_t>(spec.dims.x) *
                                 static_cast<std::size_t>(spec.dims.y) * bytesPerVoxel(spec.type));
    for (int z = 0; z < spec.dims.z; ++z) {
        if (cancel != nullptr && cancel->cancelled()) {
            out.close();
            std::error_code ec;
            std::filesystem::remove(part, ec);
            return makeError("writeSyntheticVolume(): cancelled");
        }
        syntheticSlice(spec, z, slice);
        out.write(reinterpret_cast<const char*>(slice.data()),
                  static_cast<std::streamsize>(slice.size()));
        if (!out) return makeError("writeSyntheticVolume(): write failed (disk full?)");
        if (progress) progress(static_cast<double>(z + 1) / spec.dims.z);
    }
    out.close();
    if (!out) return makeError("writeSyntheticVolume(): write failed (disk full?)");
    std::error_code ec;
    std::filesystem::rename(part, path, ec);
    if (ec) return makeError("writeSyntheticVolume(): rename: " + ec.message());
    return {};
}

}  // namespace obscura
