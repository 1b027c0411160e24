#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `vao`: volume ray-marched ambient occlusion at the first hit (birger2012,
// docs/methods/vao.md): N hemisphere rays of M steps
// through a TF-applied opacity volume (rebuilt only on TF or volume
// change), leaping empty bricks, then a depth-aware bilateral blur.
class VaoMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "vao"; }
    std::string_view description() const override {
        return "Volume ray-marched AO: N hemisphere rays x M steps through an opacity volume "
               "(built on the GPU per TF), empty bricks skipped, bilateral-blurred AO buffer.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool drawsMeshes() const override { return true; }
    // Per-pixel passes and a blur whose apron the band draws (VolumeAoPass).
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
