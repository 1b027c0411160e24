#pragma once
// The volume's scalars as a normalised 3D texture (R8 or R16), plus the
// mapping from texture value to the normalised f in [0,1] of docs/methods/baselines.md.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/volume/Volume.h"

namespace obscura {

// The 16-bit texel of `value` in a volume of wider than 8-bit type: its
// place in `range`, normalised.
std::uint16_t normalisedTexel(double value, const ValueRange& range);

class VolumeTexture : public GpuStructure {
  public:
    // Uploads 8-bit volumes as stored; other types are converted to 16-bit
    // normalised over their value range (normalisedTexel).
    static Result<std::shared_ptr<VolumeTexture>> create(const Volume& volume);
    // An R16 texture of `texels` (dims.x * dims.y * dims.z, x fastest) that
    // maps to f as given: a volume derived on the CPU (dsat3d's coarse table
    // sources).
    static Result<std::shared_ptr<VolumeTexture>> createR16(
        glm::ivec3 dims, const std::vector<std::uint16_t>& texels, float valueScale,
        float valueBias);

    const GlTexture& texture() const { return mTexture; }
    GLenum internalFormat() const { return mInternalFormat; }
    glm::ivec3 dims() const { return mDims; }
    // f = textureValue * valueScale + valueBias.
    float valueScale() const { return mScale; }
    float valueBias() const { return mBias; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    GLenum mInternalFormat = GL_R8;
    glm::ivec3 mDims{0};
    float mScale = 1.0f;
    float mBias = 0.0f;
    std::size_t mBytes = 0;
};

}  // namespace obscura
