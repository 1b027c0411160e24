#include "render/reference/ProgressiveAccumulator.h"

#include <algorithm>
#include <cmath>

#include "obscura/util/Check.h"

namespace obscura {

std::shared_ptr<ProgressiveAccumulator> ProgressiveAccumulator::create(int width, int height,
                                                                       int samplesPerBatch) {
    OBSCURA_CHECK(width > 0 && height > 0 && samplesPerBatch > 0);
    auto result = std::make_shared<ProgressiveAccumulator>();
    result->mWidth = width;
    result->mHeight = height;
    result->mSamplesPerBatch = samplesPerBatch;
    // Not cleared: the first batch writes every pixel before any is read
    // (reference_common.glsl accumulate(), reference_display.frag).
    for (GlTexture* texture : {&result->mMean, &result->mM2}) {
        *texture = createTexture(GL_TEXTURE_2D);
        glTextureStorage2D(texture->id(), 1, GL_RGBA32F, width, height);
        glTextureParameteri(texture->id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(texture->id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    }
    return result;
}

void ProgressiveAccumulator::restart(int samplesPerBatch) {
    OBSCURA_CHECK(samplesPerBatch > 0);
    mSamplesPerBatch = samplesPerBatch;
    mBatches = 0;
    mCursorRow = 0;
    mCursorCol = 0;
    mBand = {0, 0};
    mEstimatedAt = 0;
    mEstimate = {};
}

std::size_t ProgressiveAccumulator::memoryBytes() const {
    return 2 * static_cast<std::size_t>(mWidth) * static_cast<std::size_t>(mHeight) *
           sizeof(glm::vec4);
}

ProgressiveAccumulator::Band ProgressiveAccumulator::nextBand(std::int64_t pixelsWanted) {
    constexpr double TAIL = 1.25;  // rather a slightly longer band than a sliver after it
    const std::int64_t wanted = std::max<std::int64_t>(pixelsWanted, MIN_SEGMENT);
    if (mCursorCol == 0 && wanted >= mWidth) {
        const std::int64_t left = mHeight - mCursorRow;
        std::int64_t rows = std::min<std::int64_t>(wanted / mWidth, left);
        if (static_cast<double>(left) <= TAIL * static_cast<double>(rows)) rows = left;
        mBand = {mCursorRow, mCursorRow + static_cast<int>(rows), 0, mWidth};
    } else {
        const std::int64_t left = mWidth - mCursorCol;
        std::int64_t cols = std::min(wanted, left);
        if (static_cast<double>(left) <= TAIL * static_cast<double>(cols)) cols = left;
        mBand = {mCursorRow, mCursorRow + 1, mCursorCol, mCursorCol + static_cast<int>(cols)};
    }
    return mBand;
}

void ProgressiveAccumulator::finishBand() {
    if (mBand.colEnd < mWidth) {
        mCursorCol = mBand.colEnd;
        return;
    }
    mCursorCol = 0;
    mCursorRow = mBand.rowEnd;
    if (mCursorRow < mHeight) return;
    mCursorRow = 0;
    ++mBatches;
}

std::vector<glm::vec4> ProgressiveAccumulator::read(const GlTexture& texture) const {
    std::vector<glm::vec4> pixels(static_cast<std::size_t>(mWidth) *
                                  static_cast<std::size_t>(mHeight));
    // The images were written by shader image stores.
    glMemoryBarrier(GL_TEXTURE_UPDATE_BARRIER_BIT);
    glGetTextureImage(texture.id(), 0, GL_RGBA, GL_FLOAT,
                      static_cast<GLsizei>(pixels.size() * sizeof(glm::vec4)), pixels.data());
    return pixels;
}

std::vector<glm::vec4> ProgressiveAccumulator::readMean() const {
    return read(mMean);
}

std::vector<glm::vec4> ProgressiveAccumulator::readM2() const {
    return read(mM2);
}

ConvergenceEstimate ProgressiveAccumulator::convergence() {
    if (mBatches < 2 || mEstimatedAt == mBatches) return mEstimate;
    const std::vector<glm::vec4> m2 = readM2();
    const double n = mBatches;
    // Standard error of a mean of n batches: sqrt(s^2 / n), s^2 = M2 / (n-1).
    const double scale = 1.0 / ((n - 1.0) * n);
    double sum = 0.0;
    double worst = 0.0;
    auto perPixel = std::make_shared<std::vector<float>>(m2.size() * 3);
    const std::size_t width = static_cast<std::size_t>(mWidth);
    for (std::size_t i = 0; i < m2.size(); ++i) {
        const glm::vec4& v = m2[i];
        // GL rows start at the bottom; the per-pixel image starts at the top.
        const std::size_t row = static_cast<std::size_t>(mHeight) - 1 - i / width;
        const std::size_t out = (row * width + i % width) * 3;
        double pixel = 0.0;
        for (int c = 0; c < 3; ++c) {
            const double se = std::sqrt(std::max(0.0, double(v[c]) * scale));
            (*perPixel)[out + static_cast<std::size_t>(c)] = static_cast<float>(se);
            pixel += se;
        }
        pixel /= 3.0;
        sum += pixel;
        worst = std::max(worst, pixel);
    }
    mEstimate.pixelStandardError = std::move(perPixel);
    mEstimate.meanStandardError = sum / static_cast<double>(m2.size());
    mEstimate.maxStandardError = worst;
    mEstimatedAt = mBatches;
    return mEstimate;
}

}  // namespace obscura
