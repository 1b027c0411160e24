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

// A 16-bit integer volume's texels through a table of its 65536 values:
// the texels normalisedTexel gives voxel by voxel, several times sooner
// (the per-voxel conversion was most of a large volume's upload, on the
// render thread). T is std::uint16_t or std::int16_t.
template <typename T>
void normaliseThroughTable(const Volume& volume, const ValueRange& range,
                           std::vector<std::uint16_t>& out) {
    std::vector<std::uint16_t> table(65536);
    for (std::size_t bits = 0; bits < table.size(); ++bits) {
        const auto value = static_cast<T>(static_cast<std::uint16_t>(bits));
        table[bits] = normalisedTexel(static_cast<double>(value), range);
    }
    const T* in = volume.dataAs<T>();
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = table[static_cast<std::uint16_t>(in[i])];
}

void normaliseVoxels(const Volume& volume, const ValueRange& range,
                     std::vector<std::uint16_t>& out) {
    if (volume.type == ScalarType::UInt16)
        return normaliseThroughTable<std::uint16_t>(volume, range, out);
    if (volume.type == ScalarType::Int16)
        return normaliseThroughTable<std::int16_t>(volume, range, out);
    std::size_t i = 0;
    for (int z = 0; z < volume.dims.z; ++z)
        for (int y = 0; y < volume.dims.y; ++y)
            for (int x = 0; x < volume.dims.x; ++x, ++i)
                out[i] = normalisedTexel(volume.valueAt(x, y, z), range);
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
        std::vector<std::uint16_t> normalised;
        try {
            normalised.resize(volume.voxelCount());
        } catch (const std::bad_alloc&) {
            return makeError("VolumeTexture::create(): out of memory normalising " +
                             std::to_string(volume.voxelCount()) + " voxels");
        }
        normaliseVoxels(volume, range, normalised);
        result->mInternalFormat = GL_R16;
        glTextureSubImage3D(id, 0, 0, 0, 0, volume.dims.x, volume.dims.y, volume.dims.z, GL_RED,
                            GL_UNSIGNED_SHORT, normalised.data());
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
