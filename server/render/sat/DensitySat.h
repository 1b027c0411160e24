#pragma once
// DSAT3D's structure: the 3D summed-area table of the quantised,
// TF-independent scalar (diaz2010 section 5.1), built once per volume in
// three separable passes: on a GPU with compute shaders
// (shaders/sat_scan_rows.comp, then sat_scan_columns.comp along y and z), on
// a CPU rasteriser by CPU threads (DensitySatCpu.cpp; see
// docs/methods/dsat3d.md "Build").
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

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

// What a table sums per voxel instead of its quantised scalar q: values[q],
// one entry per quantised value (256 for 8-bit textures, 65536 for 16-bit),
// each at most quantMax (the table's value of 1). dsat3d's opacity table
// maps q through the TF's opacity (Dsat3dMethod.cpp).
struct SatValueMap {
    std::vector<std::uint32_t> values;
    float quantMax = 65535.0f;
};

class DensitySat : public GpuStructure {
  public:
    // Octant edges up to this many voxels keep every box sum below 2^32 for
    // 16-bit input (40^3 * 65535 < 2^32), so the modulo-2^32 table gives
    // exact sums (docs/methods/dsat3d.md "Precision").
    static constexpr int MAX_EXACT_EDGE = 40;

    // valueMap: sum valueMap->values[q] instead of q (null: q itself).
    static Result<std::shared_ptr<DensitySat>> build(const VolumeTexture& volume,
                                                     SatBuildPath path = SatBuildPath::Auto,
                                                     ScanSchedule schedule = ScanSchedule::Auto,
                                                     const SatValueMap* valueMap = nullptr);

    const GlTexture& texture() const { return mTexture; }  // R32UI, S(i) mod 2^32
    glm::ivec3 dims() const { return mDims; }
    // The summed value of 1: 255 for 8-bit textures, 65535 for 16-bit, or
    // the value map's quantMax.
    float quantMax() const { return mQuantMax; }
    SatBuildPath path() const { return mPath; }  // Gpu or Cpu, never Auto
    double buildMs() const { return mBuildMs; }  // whole build, glFinish to glFinish
    // Time of each step, glFinish between: GPU x, y, z passes; or CPU
    // readback, xy scans, z scan, upload.
    const std::array<double, 4>& stepMs() const { return mStepMs; }
    std::size_t memoryBytes() const override { return mBytes; }
    // A hash of what a value-mapped table was built from (its TF, its
    // parameters), for an entry rewritten in place when they change.
    std::uint64_t inputsKey() const { return mInputsKey; }
    void setInputsKey(std::uint64_t key) { mInputsKey = key; }

  private:
    GlTexture mTexture;
    std::uint64_t mInputsKey = 0;
    glm::ivec3 mDims{0};
    float mQuantMax = 255.0f;
    SatBuildPath mPath = SatBuildPath::Gpu;
    double mBuildMs = 0.0;
    std::array<double, 4> mStepMs{};
    std::size_t mBytes = 0;
};

}  // namespace obscura
