#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `emission-absorption`: unshaded DVR, the simplest baseline (docs/methods/baselines.md).
class EmissionAbsorptionMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "emission-absorption"; }
    std::string_view description() const override {
        return "Unshaded direct volume rendering (emission-absorption).";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool supportsTiles() const override { return true; }
    bool drawsMeshes() const override { return true; }  // depth-composited, no AO
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
