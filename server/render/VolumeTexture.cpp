#include "render/VolumeTexture.h"

#include <algorithm>
#include <cmath>
#include <new>
#include <vector>

#include "obscura/gpu/GlAllocation.h"

namespace obscura {

std::uint16_t normalisedTexel(double value, const ValueRange& range) {
    const double span = range.max > range.min ? range.max - range.min : 1.0;
    const double f = std::clamp((value - range.min) / span, 0.0, 1.0);
    return static_cast<std::uint16_t>(std::lround(f * 65535.0));
}

namespace {

// Texels are converted and uploaded a slab of slices at a time: the slab
// stays in cache between the two, and no copy of the whole volume is made
// (128 MB for 400^3 uint16 before).
constexpr std::size_t SLAB_TEXELS = std::size_t{1} << 21;

// A 16-bit integer volume's texels come through a table of its 65536
// values: the texels normalisedTexel gives voxel by voxel, several times
// sooner (the per-voxel conversion was most of a large volume's upload, on
// the render thread). Other types convert voxel by voxel.
std::vector<std::uint16_t> texelTable(const Volume& volume, const ValueRange& range) {
    if (volume.type != ScalarType::UInt16 && volume.type != ScalarType::Int16) return {};
    std::vector<std::uint16_t> table(65536);
    for (std::size_t bits = 0; bits < table.size(); ++bits) {
        const auto stored = static_cast<std::uint16_t>(bits);
        const double value = volume.type == ScalarType::Int16
                                 ? static_cast<double>(static_cast<std::int16_t>(stored))
                                 : static_cast<double>(stored);
        table[bits] = normalisedTexel(value, range);
    }
    return table;
}

// Slices [z0, z0 + slices) as 16-bit texels into `out`.
void convertSlices(const Volume& volume, const ValueRange& range,
                   const std::vector<std::uint16_t>& table, int z0, int slices,
                   std::uint16_t* out) {
    const std::size_t slice = static_cast<std::size_t>(volume.dims.x) * volume.dims.y;
    const std::size_t first = static_cast<std::size_t>(z0) * slice;
    const std::size_t count = static_cast<std::size_t>(slices) * slice;
    if (!table.empty()) {
        // uint16 or int16 alike: the table is indexed by the stored bits.
        const auto* in = volume.dataAs<std::uint16_t>() + first;
        for (std::size_t i = 0; i < count; ++i) out[i] = table[in[i]];
        return;
    }
    std::size_t i = 0;
    for (int z = z0; z < z0 + slices; ++z)
        for (int y = 0; y < volume.dims.y; ++y)
            for (int x = 0; x < volume.dims.x; ++x, ++i)
                out[i] = normalisedTexel(volume.valueAt(x, y, z), range);
}

Status uploadNormalised(GLuint texture, const Volume& volume, const ValueRange& range) {
    const glm::ivec3 d = volume.dims;
    const std::size_t slice = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y);
    const int slabSlices = static_cast<int>(
        std::clamp<std::size_t>(SLAB_TEXELS / slice, 1, static_cast<std::size_t>(d.z)));
    std::vector<std::uint16_t> slab;
    try {
        slab.resize(static_cast<std::size_t>(slabSlices) * slice);
    } catch (const std::bad_alloc&) {
        return makeError("VolumeTexture::create(): out of memory normalising a slab of " +
                         std::to_string(slabSlices) + " slices");
    }
    const std::vector<std::uint16_t> table = texelTable(volume, range);
    for (int z0 = 0; z0 < d.z; z0 += slabSlices) {
        const int slices = std::min(slabSlices, d.z - z0);
        convertSlices(volume, range, table, z0, slices, slab.data());
        glTextureSubImage3D(texture, 0, 0, 0, z0, d.x, d.y, slices, GL_RED, GL_UNSIGNED_SHORT,
                            slab.data());
    }
    return {};
}

}  // namespace

Result<std::shared_ptr<VolumeTexture>> VolumeTexture::create(const Volume& volume) {
    if (volume.voxelCount() == 0) return makeError("VolumeTexture::create(): empty volume");
    const bool bytes = volume.type == ScalarType::UInt8;
    auto texture =
        allocateTexture3D(bytes ? GL_R8 : GL_R16, volume.dims, 1, "VolumeTexture::create()");
    if (!texture) return texture.error();

    auto result = std::make_shared<VolumeTexture>();
    result->mDims = volume.dims;
    result->mTexture = std::move(*texture);
    const GLuint id = result->mTexture.id();
    const ValueRange range = volume.valueRange();
    const double span = range.max > range.min ? range.max - range.min : 1.0;

    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (bytes) {
        result->mInternalFormat = GL_R8;
        glTextureSubImage3D(id, 0, 0, 0, 0, volume.dims.x, volume.dims.y, volume.dims.z, GL_RED,
                            GL_UNSIGNED_BYTE, volume.voxels.data());
        result->mScale = static_cast<float>(255.0 / span);
        result->mBias = static_cast<float>(-range.min / span);
        result->mBytes = volume.voxelCount();
    } else {
        // Normalise to 16 bits on the CPU: one texture format for all wider
        // types keeps the shaders free of per-type paths.
        if (Status s = uploadNormalised(id, volume, range); !s) return s.error();
        result->mInternalFormat = GL_R16;
        result->mScale = 1.0f;
        result->mBias = 0.0f;
        result->mBytes = volume.voxelCount() * 2;
    }
    setTrilinearClampToEdge(result->mTexture);
    return result;
}

Result<std::shared_ptr<VolumeTexture>> VolumeTexture::createR16(
    glm::ivec3 dims, const std::vector<std::uint16_t>& texels, float valueScale, float valueBias) {
    const std::size_t count = static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) *
                              static_cast<std::size_t>(dims.z);
    if (count == 0 || texels.size() != count)
        return makeError("VolumeTexture::createR16(): " + std::to_string(texels.size()) +
                         " texels for a volume of " + std::to_string(count));
    auto texture = allocateTexture3D(GL_R16, dims, 1, "VolumeTexture::createR16()");
    if (!texture) return texture.error();
    auto result = std::make_shared<VolumeTexture>();
    result->mDims = dims;
    result->mTexture = std::move(*texture);
    result->mInternalFormat = GL_R16;
    result->mScale = valueScale;
    result->mBias = valueBias;
    result->mBytes = count * 2;
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);  // as create() leaves it
    glTextureSubImage3D(result->mTexture.id(), 0, 0, 0, 0, dims.x, dims.y, dims.z, GL_RED,
                        GL_UNSIGNED_SHORT, texels.data());
    setTrilinearClampToEdge(result->mTexture);
    return result;
}

}  // namespace obscura
