#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `vom`: vicinity occlusion maps (diaz2010 section 4, docs/methods/vom.md,
// docs/methods/vom.md): a depth map at an opacity threshold from the ray
// cast, its 2D summed-area tables built on the GPU every frame, vicinity
// shading and halos from region averages in a screen pass.
class VomMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "vom"; }
    std::string_view description() const override {
        return "Vicinity occlusion maps: screen-space AO and halos from summed-area tables of "
               "the first-hit depth map, rebuilt on the GPU every frame.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    // Per-pixel passes and region sums whose apron the band draws.
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
