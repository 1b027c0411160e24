#pragma once
// dsat3d's table at a level (issue 17: structures at the level that fits
// the budget): with `tableResolution = auto` the summed-area table has one
// cell per 1, 2 or 4 voxels along each axis, the finest whose 4 B cells fit
// SAT_TABLE_BUDGET_SHARE of the GPU budget (docs/methods/dsat3d.md, "The
// table's level"). A coarse table sums the mean of each cell's voxels: of
// their opacities for table=opacity (so an octant's opacity stays the mean
// of the voxels' opacity), of their scalars for table=density.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/util/Result.h"
#include "obscura/volume/Volume.h"
#include "render/VolumeTexture.h"

namespace obscura {

// The share of the GPU budget the table may take.
constexpr double SAT_TABLE_BUDGET_SHARE = 0.25;
constexpr int SAT_TABLE_COARSEST = 4;

// Cells of the table of `volumeDims` at `factor` voxels per cell edge.
glm::ivec3 satTableDims(glm::ivec3 volumeDims, int factor);

// GPU bytes of that table (R32UI).
std::size_t satTableBytes(glm::ivec3 volumeDims, int factor);

// The finest factor (1, 2 or 4) whose table fits the share of `budgetBytes`.
int satTableFactor(glm::ivec3 volumeDims, std::size_t budgetBytes);

// The R16 texture a table at `factor` (> 1) is scanned from: each texel the
// mean over its cell's voxels of valueOfTexel[q] (q a voxel's texel as
// VolumeTexture::create stores it: 0..255 for 8-bit data, 0..65535 for
// wider), each value at most 65535. It maps to f as `scalar` does.
Result<std::shared_ptr<VolumeTexture>> coarseSatSource(
    const Volume& volume, const VolumeTexture& scalar, int factor,
    const std::vector<std::uint32_t>& valueOfTexel);

// valueOfTexel for table=density: each texel as a 16-bit one (q * 257 for
// 8-bit data), so the cell mean is the mean scalar.
std::vector<std::uint32_t> densityValuesOf(const VolumeTexture& scalar);

}  // namespace obscura
