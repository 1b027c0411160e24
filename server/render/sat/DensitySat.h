#pragma once
// DSAT3D's structure: the 3D summed-area table of the quantised,
// TF-independent scalar (diaz2010 section 5.1), built once per volume on the
// GPU in three separable passes (shaders/sat_scan_rows.comp, then
// sat_scan_columns.comp along y and z).
#include <memory>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/VolumeTexture.h"
#include "render/sat/ScanSchedule.h"

namespace obscura {

class DensitySat : public GpuStructure {
  public:
    // Octant edges up to this many voxels keep every box sum below 2^32 for
    // 16-bit input (40^3 * 65535 < 2^32), so the modulo-2^32 table gives
    // exact sums (docs/methods/dsat3d.md "Precision").
    static constexpr int MAX_EXACT_EDGE = 40;

    static Result<std::shared_ptr<DensitySat>> build(const VolumeTexture& volume,
                                                     ScanSchedule schedule = ScanSchedule::Auto);

    const GlTexture& texture() const { return mTexture; }  // R32UI, S(i) mod 2^32
    glm::ivec3 dims() const { return mDims; }
    // Largest quantised value: 255 for 8-bit textures, 65535 for 16-bit.
    float quantMax() const { return mQuantMax; }
    double buildMs() const { return mBuildMs; }  // GPU build, glFinish to glFinish
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    glm::ivec3 mDims{0};
    float mQuantMax = 255.0f;
    double mBuildMs = 0.0;
    std::size_t mBytes = 0;
};

}  // namespace obscura
