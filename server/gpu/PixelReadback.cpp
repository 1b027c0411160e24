#include "obscura/gpu/PixelReadback.h"

#include <cstring>

#include "obscura/util/Check.h"

namespace obscura {

void PixelReadback::start(const GlTexture& texture, int width, int height) {
    OBSCURA_CHECK(width > 0 && height > 0);
    mSize = static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4;
    if (!mBuffer || mCapacity < mSize) {
        mBuffer = createBuffer();
        glNamedBufferStorage(mBuffer.id(), static_cast<GLsizeiptr>(mSize), nullptr,
                             GL_MAP_READ_BIT | GL_CLIENT_STORAGE_BIT);
        mCapacity = mSize;
    }
    glBindBuffer(GL_PIXEL_PACK_BUFFER, mBuffer.id());
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glGetTextureImage(texture.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, static_cast<GLsizei>(mSize),
                      nullptr);
    glBindBuffer(GL_PIXEL_PACK_BUFFER, 0);
    mFence = GlFence::insert();
}

std::vector<std::uint8_t> PixelReadback::finish() {
    std::vector<std::uint8_t> pixels(mSize);
    if (mSize == 0) return pixels;
    mFence.wait(~GLuint64{0});
    mFence.reset();
    const void* mapped =
        glMapNamedBufferRange(mBuffer.id(), 0, static_cast<GLsizeiptr>(mSize), GL_MAP_READ_BIT);
    OBSCURA_CHECK(mapped != nullptr);
    std::memcpy(pixels.data(), mapped, mSize);
    glUnmapNamedBuffer(mBuffer.id());
    return pixels;
}

}  // namespace obscura
