#pragma once
// Deterministic synthetic volumes of any size, for the large-volume
// benchmarks (docs/large-volumes.md): nested spherical shells of distinct
// values, a cylinder through them, smooth modulation and white noise inside
// the outer shell, exactly zero outside it (empty bricks). Generated slice by
// slice, so a volume far larger than RAM is written with one slice in memory.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/util/CancelToken.h"
#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"

namespace obscura {

struct SyntheticVolumeSpec {
    glm::ivec3 dims{64};
    ScalarType type = ScalarType::UInt16;  // UInt8 or UInt16
    std::uint64_t seed = 1;
};

enum class VolumeFileFormat { Raw, Nrrd };

// Writes slice z (dims.x * dims.y voxels, little-endian) into `out`, which
// holds exactly that many bytes.
void syntheticSlice(const SyntheticVolumeSpec& spec, int z, std::span<std::byte> out);

// The whole volume in memory (small volumes, tests).
Volume syntheticVolume(const SyntheticVolumeSpec& spec);

// Streams the volume to `path` (Raw: headerless; Nrrd: attached header,
// raw encoding). `progress` gets the fraction done; a cancel stops it and
// removes the partial file. Writes to path + ".part" and renames at the end.
Status writeSyntheticVolume(const SyntheticVolumeSpec& spec, const std::filesystem::path& path,
                            VolumeFileFormat format,
                            const std::function<void(double)>& progress = {},
                            const CancelToken* cancel = nullptr);

// The NRRD header of an attached raw little-endian volume.
std::string nrrdHeader(glm::ivec3 dims, ScalarType type);

}  // namespace obscura
