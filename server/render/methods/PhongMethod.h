#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `phong`: Blinn-Phong with precomputed central-difference gradients and a
// gradient-magnitude fade (docs/methods/baselines.md).
class PhongMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "phong"; }
    std::string_view description() const override {
        return "Blinn-Phong shading with central-difference gradients, faded by gradient "
               "magnitude.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool supportsTiles() const override { return true; }
    bool drawsMeshes() const override { return true; }  // depth-composited, no AO
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
