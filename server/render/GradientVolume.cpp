#include "render/GradientVolume.h"

#include "render/GradientBuild.h"

namespace obscura {

Result<std::shared_ptr<GradientVolume>> GradientVolume::build(ProgramCache& programs,
                                                              const VolumeTexture& volume) {
    auto build = GradientBuild::begin(volume);
    if (!build) return build.error();
    if (Status s = (*build)->advance(programs, volume); !s) return s.error();
    return (*build)->finish();
}

std::shared_ptr<GradientVolume> GradientVolume::adopt(GlTexture texture, std::size_t bytes) {
    auto volume = std::make_shared<GradientVolume>();
    volume->mTexture = std::move(texture);
    volume->mBytes = bytes;
    return volume;
}

}  // namespace obscura
