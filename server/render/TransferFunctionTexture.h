#pragma once
// The baked, step-corrected TF table as a 1D RGBA32F texture.
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "obscura/render/TransferFunction.h"

namespace obscura {

inline constexpr int TF_TABLE_SIZE = 4096;

class TransferFunctionTexture : public GpuStructure {
  public:
    static std::shared_ptr<TransferFunctionTexture> build(const TransferFunction& tf,
                                                          double stepRatio);
    const GlTexture& texture() const { return mTexture; }
    const std::vector<glm::vec4>& table() const { return mTable; }
    std::size_t memoryBytes() const override { return mTable.size() * sizeof(glm::vec4); }

  private:
    GlTexture mTexture;
    std::vector<glm::vec4> mTable;
};

}  // namespace obscura
