#pragma once
#include <string>

#include "obscura/render/RenderMethod.h"
#include "obscura/render/Scene.h"

namespace obscura {

// `dsat3d`: ambient occlusion at the first hit from a 3D summed-area table of
// the TF-independent density, 8 octant averages per point (diaz2010 section
// 5, docs/methods/dsat3d.md).
class Dsat3dMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "dsat3d"; }
    std::string_view description() const override {
        return "Summed-area table AO: a 3D SAT of each voxel's TF opacity (or of the scalar, "
               "the paper's form), at the level that fits the GPU budget; occlusion from 8 "
               "octant means at the first hit.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;
    // The cache key of the volume's density table (tests look it up).
    static std::string densitySatKey(const Scene& scene, int factor = 1);
};

}  // namespace obscura
