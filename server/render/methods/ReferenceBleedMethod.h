#pragma once
#include "obscura/render/RenderMethod.h"

namespace obscura {

// `reference-bleed`: ground truth for lhist's ambient occlusion and colour
// bleeding (docs/methods/reference-bleed.md). The environment terms E_env
// and O_env of every voxel and hemisphere are gathered directly, by
// transmittance rays or as lhist's unclustered histogram sums
// (render/reference/BleedEnvironment.h), and shaded with lhist's own DVR or
// isosurface formula (shaders/lhist_shade.glsl), so that lhist against it
// measures the cluster approximation alone.
class ReferenceBleedMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "reference-bleed"; }
    std::string_view description() const override {
        return "Reference for lhist: per-voxel E_env/O_env of both hemispheres gathered by "
               "transmittance rays (or as unclustered 1/d^2 histogram sums) within r, shaded "
               "with lhist's DVR or isosurface formula; recomputed on TF changes (seconds).";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    Status render(RenderContext& context, FrameTarget& target) override;
};

}  // namespace obscura
