#pragma once
// Accumulation state of a progressive reference renderer (docs/methods/evaluation.md): per pixel
// the running mean and the sum of squared deviations (Welford) of independent batch estimates, as
// two RGBA32F images, and the batch count. Cached under a key naming everything the image depends
// on, so any change starts a new accumulation and an unchanged scene adds batches.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "obscura/gpu/GlObjects.h"
#include "obscura/render/StructureCache.h"

namespace obscura {

struct ConvergenceEstimate {
    double meanStandardError = 0.0;  // mean over pixels and RGB of sqrt(s^2 / n)
    double maxStandardError = 0.0;   // max over pixels of the RGB mean of sqrt(s^2 / n)
    // sqrt(s^2 / n) per pixel and RGB channel, top row first (linear units).
    std::shared_ptr<const std::vector<float>> pixelStandardError;
};

class ProgressiveAccumulator : public GpuStructure {
  public:
    // Images of the viewport's size (the first batch writes them); `samplesPerBatch`
    // samples make one batch.
    static std::shared_ptr<ProgressiveAccumulator> create(int width, int height,
                                                          int samplesPerBatch);

    // Starts over on the same images: no batch, no band, no estimate.
    void restart(int samplesPerBatch);

    const GlTexture& mean() const { return mMean; }
    const GlTexture& m2() const { return mM2; }
    int width() const { return mWidth; }
    int height() const { return mHeight; }
    std::uint32_t batches() const { return mBatches; }
    int samplesPerBatch() const { return mSamplesPerBatch; }
    std::uint64_t samples() const {
        return std::uint64_t{mBatches} * static_cast<std::uint64_t>(mSamplesPerBatch);
    }
    // A batch may be split into bands drawn on successive frames so a
    // frame's cost stays bounded (no GPU watchdog). Each frame asks for as
    // many pixels as its budget allows, so bands follow the cost as it
    // varies over the image (rows through tissue cost ten times empty ones).
    // A band is whole rows, or a segment of one row (one row of a 2048²
    // reference-ao frame took 300 ms on llvmpipe): every pixel of a batch is
    // drawn once, in order, bottom row first.
    struct Band {
        int rowBegin;
        int rowEnd;
        int colBegin = 0;
        int colEnd = 0;
        int pixels() const { return (rowEnd - rowBegin) * (colEnd - colBegin); }
    };
    // The next band: about `pixelsWanted` pixels (at least MIN_SEGMENT), or
    // the rest of its row or batch when that is within a quarter more.
    Band nextBand(std::int64_t pixelsWanted);
    static constexpr int MIN_SEGMENT = 16;
    // After drawing nextBand(): the batch is complete once its last band is in.
    void finishBand();
    // No band of a batch drawn yet: every pixel has the same number of samples.
    bool batchComplete() const { return mCursorRow == 0 && mCursorCol == 0; }

    // Float readback of the images, bottom row first (GL order). GL thread;
    // waits for the GPU.
    std::vector<glm::vec4> readMean() const;
    std::vector<glm::vec4> readM2() const;

    // Standard error of the pixel means from the spread of the batches
    // (s^2 = M2 / (n - 1)); needs n >= 2 batches. Read back once per batch
    // count and then remembered.
    ConvergenceEstimate convergence();

    std::size_t memoryBytes() const override;

  private:
    std::vector<glm::vec4> read(const GlTexture& texture) const;

    GlTexture mMean;
    GlTexture mM2;
    int mWidth = 0;
    int mHeight = 0;
    int mSamplesPerBatch = 1;
    std::uint32_t mBatches = 0;
    // The first pixel of the batch not drawn yet, and the band being drawn.
    int mCursorRow = 0;
    int mCursorCol = 0;
    Band mBand{0, 0};
    std::uint32_t mEstimatedAt = 0;
    ConvergenceEstimate mEstimate;
};

}  // namespace obscura
