#pragma once
// The local histograms of Eq. 2, packed, on the GPU (shaders/
// lhist_histograms.comp; docs/methods/lhist-preprocessing.md section 1): the
// same sums as LocalHistogramKernel followed by HistogramPacking::pack, for
// every voxel of a slab of slices at once. Matches the CPU path within the
// float rounding of a different summation order (LhistGpuGLTest).
#include <vector>

#include "obscura/gpu/GlObjects.h"
#include "obscura/gpu/GlProgram.h"
#include "obscura/util/Result.h"
#include "render/lhist/HistogramPacking.h"
#include "render/lhist/LocalHistograms.h"

namespace obscura {

class LocalHistogramsGpu {
  public:
    // Uploads the voxels' bins and values, the sphere's offsets and the
    // packing's shares (needs a current GL 4.5 context).
    static Result<LocalHistogramsGpu> create(const BinnedVolume& volume,
                                             const LocalHistogramKernel& kernel,
                                             const HistogramPacking& packing, glm::dvec3 spacing);

    // Packed forward then backward histogram (2 x packedBins floats) of every
    // voxel of slices [zBegin, zEnd), x fastest; at most MAX_SLAB_FLOATS.
    Result<std::vector<float>> compute(int zBegin, int zEnd) const;

    static constexpr std::size_t MAX_SLAB_FLOATS = std::size_t{1} << 26;  // 256 MiB

  private:
    GlProgram mProgram;
    GlBuffer mVoxels, mValues, mOffsets, mSteps, mShareBegin, mShares;
    glm::ivec3 mDims{0};
    glm::vec3 mSpacingOverMin{1.0f};
    glm::ivec3 mExtent{0};
    int mOffsetCount = 0;
    int mPackedBins = 0;
    float mNormalisation = 1.0f;
};

}  // namespace obscura
