#pragma once
// A label volume as an integer 3D texture (R8UI or R16UI, nearest: ids are
// not interpolated), uploaded only for methods that select structures.
#include <memory>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/volume/Volume.h"

namespace obscura {

class LabelTexture : public GpuStructure {
  public:
    static Result<std::shared_ptr<LabelTexture>> create(const Volume& labels);

    const GlTexture& texture() const { return mTexture; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    std::size_t mBytes = 0;
};

}  // namespace obscura
