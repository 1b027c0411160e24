#pragma once
// DSAT3D's structure: the 3D summed-area table of the quantised,
// TF-independent scalar (diaz2010 section 5.1), built once per volume in
// three separable passes: on a GPU with compute shaders
// (shaders/sat_scan_rows.comp, then sat_scan_columns.comp along y and z), on
// a CPU rasteriser by CPU threads (DensitySatCpu.cpp; see
// docs/methods/dsat3d.md "Build").
#include <array>
#include <memory>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"
#include "render/VolumeTexture.h"
#include "render/sat/ScanSchedule.h"

namespace obscura {

// Where the table is built. Both give the same table, bit for bit.
enum class SatBuildPath {
    Auto,  // Cpu on CPU rasterisers (llvmpipe), Gpu elsewhere
    Gpu,   // three compute passes on the GL device
    Cpu,   // read the texels back, scan on CPU threads, upload the table
};

class DensitySat : public GpuStructure {
  public:
    // Octant edges up to this many voxels keep every box sum below 2^32 for
    // 16-bit input (40^3 * 65535 < 2^32), so the modulo-2^32 table gives
    // exact sums (docs/methods/dsat3d.md "Precision").
    static constexpr int MAX_EXACT_EDGE = 40;

    static Result<std::shared_ptr<DensitySat>> build(const VolumeTexture& volume,
                                                     SatBuildPath path = SatBuildPath::Auto,
                                                     ScanSchedule schedule = ScanSchedule::Auto);

    const GlTexture& texture() const { return mTexture; }  // R32UI, S(i) mod 2^32
    glm::ivec3 dims() const { return mDims; }
    // Largest quantised value: 255 for 8-bit textures, 65535 for 16-bit.
    float quantMax() const { return mQuantMax; }
    SatBuildPath path() const { return mPath; }  // Gpu or Cpu, never Auto
    double buildMs() const { return mBuildMs; }  // whole build, glFinish to glFinish
    // Time of each step, glFinish between: GPU x, y, z passes; or CPU
    // readback, xy scans, z scan, upload.
    const std::array<double, 4>& stepMs() const { return mStepMs; }
    std::size_t memoryBytes() const override { return mBytes; }

  private:
    GlTexture mTexture;
    glm::ivec3 mDims{0};
    float mQuantMax = 255.0f;
    SatBuildPath mPath = SatBuildPath::Gpu;
    double mBuildMs = 0.0;
    std::array<double, 4> mStepMs{};
    std::size_t mBytes = 0;
};

}  // namespace obscura
