#pragma once
// Precomputed gradient + scalar volume (see shaders/gradient_build.comp).
#include <memory>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/VolumeTexture.h"

namespace obscura {

class ProgramCache;

class GradientVolume : public GpuStructure {
  public:
    // Built on the GPU from the scalar texture in one call (GradientBuild
    // builds it in steps): RGBA8 for 8-bit volumes, RGBA16 for wider ones
    // (the scalar keeps its precision).
    static Result<std::shared_ptr<GradientVolume>> build(ProgramCache& programs,
                                                         const VolumeTexture& volume);
    // A texture GradientBuild filled, of `bytes`.
    static std::shared_ptr<GradientVolume> adopt(GlTexture texture, std::size_t bytes);

    const GlTexture& texture() const { return mTexture; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    std::size_t mBytes = 0;
};

}  // namespace obscura
