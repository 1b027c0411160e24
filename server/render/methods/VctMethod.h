#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `vct`: cone-traced ambient occlusion at the first hit (birger2012 future
// work, docs/methods/vao.md): a few wide cones
// over the mip pyramid of the opacity volume, the level from the cone's
// diameter.
class VctMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "vct"; }
    std::string_view description() const override {
        return "Cone-traced AO: a few wide cones over the mip pyramid of the opacity volume, mip "
               "level from the cone diameter (mips average opacity: an approximation).";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool drawsMeshes() const override { return true; }
    // Per-pixel passes and a blur whose apron the band draws (VolumeAoPass).
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
