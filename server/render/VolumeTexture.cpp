#include "render/VolumeTexture.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace obscura {

Result<std::shared_ptr<VolumeTexture>> VolumeTexture::create(const Volume& volume) {
    if (volume.voxelCount() == 0) return makeError("VolumeTexture::create(): empty volume");
    GLint maxSize = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &maxSize);
    if (volume.dims.x > maxSize || volume.dims.y > maxSize || volume.dims.z > maxSize)
        return makeError("VolumeTexture::create(): dimensions exceed GL_MAX_3D_TEXTURE_SIZE " +
                         std::to_string(maxSize));

    auto result = std::make_shared<VolumeTexture>();
    result->mDims = volume.dims;
    result->mTexture = createTexture(GL_TEXTURE_3D);
    const GLuint id = result->mTexture.id();
    const ValueRange range = volume.valueRange();
    const double span = range.max > range.min ? range.max - range.min : 1.0;

    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (volume.type == ScalarType::UInt8) {
        result->mInternalFormat = GL_R8;
        glTextureStorage3D(id, 1, GL_R8, volume.dims.x, volume.dims.y, volume.dims.z);
        glTextureSubImage3D(id, 0, 0, 0, 0, volume.dims.x, volume.dims.y, volume.dims.z, GL_RED,
                            GL_UNSIGNED_BYTE, volume.voxels.data());
        result->mScale = static_cast<float>(255.0 / span);
        result->mBias = static_cast<float>(-range.min / span);
        result->mBytes = volume.voxelCount();
    } else {
        // Normalise to 16 bits on the CPU: one texture format for all wider
        // types keeps the shaders free of per-type paths.
        std::vector<std::uint16_t> normalised(volume.voxelCount());
        std::size_t i = 0;
        for (int z = 0; z < volume.dims.z; ++z) {
            for (int y = 0; y < volume.dims.y; ++y)
                for (int x = 0; x < volume.dims.x; ++x, ++i) {
                    const double f =
                        std::clamp((volume.valueAt(x, y, z) - range.min) / span, 0.0, 1.0);
                    normalised[i] = static_cast<std::uint16_t>(std::lround(f * 65535.0));
                }
        }
        result->mInternalFormat = GL_R16;
        glTextureStorage3D(id, 1, GL_R16, volume.dims.x, volume.dims.y, volume.dims.z);
        glTextureSubImage3D(id, 0, 0, 0, 0, volume.dims.x, volume.dims.y, volume.dims.z, GL_RED,
                            GL_UNSIGNED_SHORT, normalised.data());
        result->mScale = 1.0f;
        result->mBias = 0.0f;
        result->mBytes = volume.voxelCount() * 2;
    }
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTextureParameteri(id, GL_TEXTURE_WRAP_R, GL_CLAMP_TO_EDGE);
    return result;
}

}  // namespace obscura
