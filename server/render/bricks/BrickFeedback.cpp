#include "render/bricks/BrickFeedback.h"

#include <bit>

#include "obscura/gpu/GlAllocation.h"
#include "render/ShaderBindings.h"

namespace obscura {

Result<BrickFeedback> BrickFeedback::create(std::uint64_t brickCount) {
    if (brickCount == 0 || brickCount > (std::uint64_t{1} << 32))
        return makeError("BrickFeedback::create(): " + std::to_string(brickCount) + " bricks");
    BrickFeedback feedback;
    feedback.mBrickCount = brickCount;
    feedback.mWords = static_cast<std::uint32_t>((brickCount + 31) / 32);
    feedback.mBuffer = createBuffer();
    clearGlErrors();
    glNamedBufferStorage(feedback.mBuffer.id(), static_cast<GLsizeiptr>(feedback.memoryBytes()),
                         nullptr, GL_DYNAMIC_STORAGE_BIT);
    if (Status s = glAllocationStatus("BrickFeedback::create()", "the feedback buffer"); !s)
        return s.error();
    feedback.mBits.resize(std::size_t{2} * feedback.mWords);
    return feedback;
}

void BrickFeedback::clear() {
    const GLuint zero = 0;
    glClearNamedBufferData(mBuffer.id(), GL_R32UI, GL_RED_INTEGER, GL_UNSIGNED_INT, &zero);
}

void BrickFeedback::bind() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_BRICK_FEEDBACK, mBuffer.id());
}

void BrickFeedback::unbind() const {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_BRICK_FEEDBACK, 0);
}

BrickFeedbackReport BrickFeedback::read(std::size_t maxMissing) {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    glGetNamedBufferSubData(mBuffer.id(), 0, static_cast<GLsizeiptr>(memoryBytes()), mBits.data());
    BrickFeedbackReport report;
    for (std::uint32_t half = 0; half < 2; ++half) {
        for (std::uint32_t w = 0; w < mWords; ++w) {
            std::uint32_t bits = mBits[half * mWords + w];
            while (bits != 0) {
                const std::uint64_t brick = std::uint64_t{w} * 32 + std::countr_zero(bits);
                bits &= bits - 1;
                if (brick >= mBrickCount) continue;
                if (half == 1) {
                    report.used.push_back(brick);
                } else {
                    ++report.missingTotal;
                    if (report.missing.size() < maxMissing) report.missing.push_back(brick);
                }
            }
        }
    }
    return report;
}

}  // namespace obscura
