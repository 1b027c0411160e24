#pragma once
#include <string>

#include "obscura/render/RenderMethod.h"
#include "obscura/render/Scene.h"

namespace obscura {

// `lightvol`: illumination volume with shadowing and scattering
// (ropinski2010, docs/methods/lightvol.md). Light is
// propagated slice by slice through the volume from the light on the GPU;
// the ray caster multiplies every sample by the stored chromaticity and
// transmittance. Rebuilt only when the volume, TF, light or its own
// parameters change; camera moves reuse it (except for the headlight, whose
// direction is the camera's).
class LightVolumeMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "lightvol"; }
    std::string_view description() const override {
        return "Illumination volume (shadows and scattering): light propagated slice by slice "
               "from the light, hard-shadow luminance and cone-blurred chromaticity, blended over "
               "the two largest faces; rebuilt on TF or light changes only. Optional chroma "
               "subsampling, and an eye pass (scattering towards the camera) redone on camera "
               "moves only.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;
    // The cache keys of the volume's illumination and eye volumes (tests).
    static std::string illuminationKey(const Scene& scene);
    static std::string eyeScatteringKey(const Scene& scene);
};

}  // namespace obscura
