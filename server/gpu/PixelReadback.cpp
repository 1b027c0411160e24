#include "obscura/gpu/PixelReadback.h"

#include <cstring>
#include <new>
#include <string>

#include "obscura/gpu/GlAllocation.h"

namespace obscura {

Status PixelReadback::start(const GlTexture& texture, int width, int rows, int firstRow) {
    mFence.reset();
    mSize = 0;
    if (width <= 0 || rows <= 0 || firstRow < 0)
        return makeError("PixelReadback::start(): empty image " + std::to_string(width) + "x" +
                         std::to_string(rows) + " at row " + std::to_string(firstRow));
    const std::size_t size = static_cast<std::size_t>(width) * static_cast<std::size_t>(rows) * 4;
    if (!mBuffer || mCapacity < size) {
        mBuffer.reset();
        mCapacity = 0;
        clearGlErrors();
        GlBuffer buffer = createBuffer();
        glNamedBufferStorage(buffer.id(), static_cast<GLsizeiptr>(size), nullptr,
                             GL_MAP_READ_BIT | GL_CLIENT_STORAGE_BIT);
        if (Status s = glAllocationStatus("PixelReadback::start()",
                                          std::to_string(size) + " B pixel buffer");
            !s)
            return s;
        mBuffer = std::move(buffer);
        mCapacity = size;
    }
    mSize = size;
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mBuffer.id());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureSubImage(texture.id(), 0, 0, firstRow, 0, width, rows, 1, GL_RGBA, GL_UNSIGNED_BYTE,
                         static_cast<GLsizei>(mSize), nullptr);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    mFence = GlFence::insert();
    return {};
}

Result<std::vector<std::uint8_t>> PixelReadback::finish(std::chrono::nanoseconds timeout) {
    if (mSize == 0) return std::vector<std::uint8_t>{};
    const bool done = mFence.wait(timeoutNs(timeout));
    mFence.reset();
    if (!done) {
        mSize = 0;
        return makeError(
            "PixelReadback::finish(): the GPU did not finish the copy within " +
            std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count()) +
            " ms");
    }
    std::vector<std::uint8_t> pixels;
    try {
        pixels.resize(mSize);
    } catch (const std::bad_alloc&) {
        return makeError("PixelReadback::finish(): out of memory for " + std::to_string(mSize) +
                         " B of pixels");
    }
    const void* mapped =
        glMapNamedBufferRange(mBuffer.id(), 0, static_cast<GLsizeiptr>(mSize), GL_MAP_READ_BIT);
    if (mapped == nullptr) return makeError("PixelReadback::finish(): cannot map the pixel buffer");
    std::memcpy(pixels.data(), mapped, mSize);
    glUnmapNamedBuffer(mBuffer.id());
    return pixels;
}

}  // namespace obscura
