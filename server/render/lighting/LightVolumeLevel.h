#pragma once
// lightvol's level when it follows the image (`levelFromImage`): no
// illumination cell finer than a pixel (issue 17, "no structure finer than
// the image can show"). Cells coarser than the image show on surfaces as
// their lattice (docs/methods/lightvol.md); cells finer than a pixel cost
// memory and build time that no pixel shows.
#include <cstddef>

#include <glm/glm.hpp>

#include "obscura/render/Scene.h"
#include "render/PixelFootprint.h"

namespace obscura {

// Cells at most, whatever the image asks: 2^24 cells are 64 MiB as RGBA8
// and 128 MiB per RGBA16F propagation temporary.
constexpr double MAX_IMAGE_LEVEL_CELLS = 16777216.0;
// The share of the GPU budget the level's volume may take.
constexpr double IMAGE_LEVEL_BUDGET_SHARE = 0.25;

// The cells a level may have under a GPU budget of `budgetBytes`: its
// volume (`bytesPerCell`) within IMAGE_LEVEL_BUDGET_SHARE of it, and at
// most MAX_IMAGE_LEVEL_CELLS.
double imageLevelCellCap(std::size_t budgetBytes, double bytesPerCell);

// The finest level of the ladder 1, 1/2, 1/4, 1/8 (illumination cells per
// voxel of the smallest spacing, as `resolution` with isotropic cells) whose
// cells are at least one pixel wide at the volume's centre and whose grid
// (illuminationDims) has at most `maxCells` cells (imageLevelCellCap). A ladder, not
// a continuum, so that a zoom rebuilds only when it crosses a level.
float imageLevelResolution(glm::ivec3 volumeDims, glm::vec3 boxSize, glm::dvec3 spacing,
                           bool isotropicCells, float pixelMm,
                           double maxCells = MAX_IMAGE_LEVEL_CELLS);

}  // namespace obscura
