#pragma once
#include <array>
#include <vector>

#include "obscura/render/RenderMethod.h"
#include "render/lighting/MdosKernel.h"

namespace obscura {

// The slice-based renderer of solteszova2010 (after Schott 2009; docs/methods/mdos.md):
// view-aligned slices composited front to back with ping-pong targets. Three methods share it:
//   `slices`: no occlusion (the timing baseline),
//   `dos`:    directional occlusion from the headlight, circular kernel,
//   `mdos`:   the scene's light anywhere in the view hemisphere, elliptical
//             kernel tilted towards it (clamped at the aperture limit).
enum class SliceShading { Plain, HeadlightOcclusion, DirectionalOcclusion };

class SliceMethod final : public RenderMethod {
  public:
    explicit SliceMethod(SliceShading shading) : mShading(shading) {}
    std::string_view name() const override;
    std::string_view description() const override;
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    // `slices` composites each pixel on its own, so it draws bands of rows;
    // dos and mdos spread occlusion across the image slice after slice, so a
    // band would need every row.
    bool supportsTiles() const override { return mShading == SliceShading::Plain; }
    Status render(RenderContext& context, FrameTarget& target) override;

  private:
    SliceShading mShading;
    // The kernel is rebuilt only when tilt, aperture, light direction, slice
    // distance, fall-off or tap count change (paper section 3.4).
    std::array<float, 7> mKernelKey{};
    std::vector<KernelTap> mKernel;
};

}  // namespace obscura
