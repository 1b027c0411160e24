#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <utility>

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
class IlluminationVolume;
class TransferFunctionTexture;
class VolumeTexture;
struct LightVolumeInputs;

class LightVolumeMethod final : public RenderMethod {
  public:
    LightVolumeMethod();
    ~LightVolumeMethod() override;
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
    // A dropped frame unpins its volume; a session that leaves loses its builds.
    void forget(std::uint64_t requester) override;
    void depart(std::uint64_t requester) override;
    // The cache keys of the volume's illumination and eye volumes (tests).
    // `budgetBytes`: the structure cache's budget, which bounds the level.
    static std::string illuminationKey(const Scene& scene, std::size_t budgetBytes);
    static std::string eyeScatteringKey(const Scene& scene);

  private:
    // A requester's build in steps of one level, its preview, and what the
    // frame in progress shades with (defined in the .cpp).
    struct Pending;
    struct Illumination;

    // The illumination this frame shades with: the level's volume when it
    // is current, else, with a structure budget, the build advanced within
    // it and, until it is done, a coarse preview.
    Result<Illumination> illuminationFor(RenderContext& context, const VolumeTexture& scalar,
                                         const TransferFunctionTexture& tfReference,
                                         const LightVolumeInputs& inputs, std::uint64_t key,
                                         const std::string& cacheKey);
    Result<std::shared_ptr<IlluminationVolume>> previewFor(RenderContext& context,
                                                           const VolumeTexture& scalar,
                                                           const TransferFunctionTexture& tf,
                                                           const LightVolumeInputs& inputs,
                                                           std::uint64_t key, Pending& pending);
    Pending& pendingFor(std::uint64_t requester, const std::string& cacheKey);
    std::size_t pendingBytes() const;

    // By requester and level key: one build per level a session draws at.
    std::map<std::pair<std::uint64_t, std::string>, std::unique_ptr<Pending>> mPending;
    std::uint64_t mUses = 0;
};

}  // namespace obscura
