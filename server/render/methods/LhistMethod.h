#pragma once
#include <memory>
#include <string>

#include "obscura/render/RenderMethod.h"
#include "obscura/render/Scene.h"
#include "render/lhist/ClusteredHistograms.h"

namespace obscura {

// `lhist`: dynamic ambient occlusion and colour bleeding from clustered
// local histograms (ropinski2008, docs/methods/lhist.md).
// The TF-independent preprocessing (cluster ids per voxel and a codebook)
// comes from lhistPreprocessing (render/lhist/LhistAccess.h); a TF change recomputes only
// the per-cluster table of E_env and O_env. While the preprocessing runs in
// the background the method draws plain Blinn-Phong.
class LhistMethod final : public RenderMethod {
  public:
    std::string_view name() const override { return "lhist"; }
    std::string_view description() const override {
        return "Local-histogram AO and colour bleeding: per-voxel cluster ids of TF-independent "
               "hemisphere histograms (preprocessed once, cached on disk), a per-cluster "
               "E_env/O_env table recomputed on TF changes; DVR or isosurface mode, glow.";
    }
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    bool supportsTiles() const override { return true; }
    Status render(RenderContext& context, FrameTarget& target) override;

    // The preprocessing parameters the scene's method parameters select.
    static LhistParameters preprocessingParameters(const ParameterValues& values);
    // The cache key of the cluster-id volume (tests look it up).
    static std::string clusterIdsKey(const Scene& scene, const LhistParameters& parameters);
    // Draws with a given preprocessing result, cached under the scene's
    // volume and `parameters` (render() passes RenderContext's result).
    static Status drawWith(RenderContext& context, FrameTarget& target,
                           const ClusteredHistograms& histograms,
                           const LhistParameters& parameters);
};

}  // namespace obscura
