#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include <glm/vec2.hpp>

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
    explicit SliceMethod(SliceShading shading);
    ~SliceMethod() override;
    std::string_view name() const override;
    std::string_view description() const override;
    const std::vector<ParameterSpec>& parameters() const override;
    std::vector<StructureDeclaration> structures() const override;
    // `slices` composites each pixel on its own, so it draws bands of rows;
    // dos and mdos spread occlusion across the image slice after slice, so a
    // band would need every row.
    bool supportsTiles() const override { return mShading == SliceShading::Plain; }
    // A long frame is drawn instead as ranges of its sweep (Scene::sweep):
    // the slice buffers and pass accumulation are kept for the requester
    // between ranges, so the frames of others drawn in between (on the
    // shared buffers) do not touch them.
    bool supportsSweeps() const override { return true; }
    void forget(std::uint64_t requester) override;
    Status render(RenderContext& context, FrameTarget& target) override;

  private:
    struct Sweep;
    // The targets for this range: the requester's kept sweep when it goes on
    // (or begins and does not end here), else the viewport's shared scratch
    // in `whole`. `end` becomes the whole sweep when no sweep can be kept.
    Result<Sweep*> sweepFor(RenderContext& context, Sweep& whole, int passes, int steps, int first,
                            int& end);
    Result<std::unique_ptr<Sweep>> keepSweep(glm::ivec2 size, int passes, int steps) const;

    SliceShading mShading;
    // In-progress sweeps, one per requester (a session), freed when the
    // sweep ends, another begins, or forget() is called.
    std::map<std::uint64_t, std::unique_ptr<Sweep>> mSweeps;
    // The kernel is rebuilt only when tilt, aperture, light direction, slice
    // distance, fall-off or tap count change (paper section 3.4).
    std::array<float, 7> mKernelKey{};
    std::vector<KernelTap> mKernel;
};

}  // namespace obscura
