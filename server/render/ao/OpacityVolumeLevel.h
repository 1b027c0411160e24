#pragma once
// vao/vct's opacity-volume factor with `resolution = auto` (issue 17:
// structures at the level that fits the budget): voxels per texel along
// each axis, 1, 2 or 4 (docs/methods/vao.md, "The opacity volume's level").
// It does not follow the image: a coarser opacity volume smears opacity out
// of the surfaces into the space the AO rays start in, which darkens the AO
// at every viewport (half resolution: FLIP 1.9x on the bonsai at 128^2,
// where its texels are smaller than a pixel).
#include <cstddef>

#include <glm/glm.hpp>

namespace obscura {

// The share of the GPU budget one opacity volume may take.
constexpr double OPACITY_VOLUME_BUDGET_SHARE = 0.25;

// The finest factor whose volume (R16F, 8/7 of that with mips) is within
// OPACITY_VOLUME_BUDGET_SHARE of `budgetBytes`; 4 at most.
int opacityVolumeFactor(glm::ivec3 volumeDims, std::size_t budgetBytes, bool mipmapped);

// GPU bytes of the opacity volume of `volumeDims` at `factor`.
double opacityVolumeBytes(glm::ivec3 volumeDims, int factor, bool mipmapped);

}  // namespace obscura
