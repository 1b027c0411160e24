#include "FrameTexture.h"

#include <algorithm>
#include <utility>
#include <vector>

#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>

namespace obscura::native {

FrameTexture::FrameTexture() = default;

FrameTexture::~FrameTexture() {
    release();
}

FrameTexture::FrameTexture(FrameTexture&& other) noexcept
    : mTexture(std::exchange(other.mTexture, 0)),
      mFramebuffer(std::exchange(other.mFramebuffer, 0)),
      mWidth(std::exchange(other.mWidth, 0)),
      mHeight(std::exchange(other.mHeight, 0)) {}

FrameTexture& FrameTexture::operator=(FrameTexture&& other) noexcept {
    if (this != &other) {
        release();
        mTexture = std::exchange(other.mTexture, 0);
        mFramebuffer = std::exchange(other.mFramebuffer, 0);
        mWidth = std::exchange(other.mWidth, 0);
        mHeight = std::exchange(other.mHeight, 0);
    }
    return *this;
}

void FrameTexture::release() {
    if (mFramebuffer != 0) glDeleteFramebuffers(1, &mFramebuffer);
    if (mTexture != 0) glDeleteTextures(1, &mTexture);
    mFramebuffer = 0;
    mTexture = 0;
    mWidth = 0;
    mHeight = 0;
}

void FrameTexture::upload(const RgbaImage& image) {
    if (mTexture == 0) {
        glGenTextures(1, &mTexture);
        glGenFramebuffers(1, &mFramebuffer);
    }
    GLint previous = 0;
    glGetIntegerv(GL_TEXTURE_BINDING_2D, &previous);
    glBindTexture(GL_TEXTURE_2D, mTexture);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_UNPACK_ROW_LENGTH, 0);
    if (image.width != mWidth || image.height != mHeight) {
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, image.rgba.data());
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
        glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        mWidth = image.width;
        mHeight = image.height;
        glBindFramebuffer(GL_READ_FRAMEBUFFER, mFramebuffer);
        glFramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, mTexture,
                               0);
        glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    } else {
        glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, image.width, image.height, GL_RGBA,
                        GL_UNSIGNED_BYTE, image.rgba.data());
    }
    glBindTexture(GL_TEXTURE_2D, static_cast<GLuint>(previous));
}

void FrameTexture::draw(const PixelRect& target, int framebufferHeight) const {
    if (empty() || target.width <= 0 || target.height <= 0) return;
    glBindFramebuffer(GL_READ_FRAMEBUFFER, mFramebuffer);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    // Texture row 0 is the image's top row, the window's origin is bottom-left:
    // swapping the destination's y bounds flips it upright.
    const int top = framebufferHeight - target.y;
    const int bottom = top - target.height;
    const bool exact = target.width == mWidth && target.height == mHeight;
    glBlitFramebuffer(0, 0, mWidth, mHeight, target.x, top, target.x + target.width, bottom,
                      GL_COLOR_BUFFER_BIT, exact ? GL_NEAREST : GL_LINEAR);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
}

void clearWindow(int framebufferWidth, int framebufferHeight) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, framebufferWidth, framebufferHeight);
    glDisable(GL_SCISSOR_TEST);
    glClearColor(0.08f, 0.08f, 0.09f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
}

RgbaImage readWindowPixels(const PixelRect& rect, int framebufferHeight) {
    RgbaImage image;
    image.width = rect.width;
    image.height = rect.height;
    std::vector<std::uint8_t> bottomUp(static_cast<std::size_t>(rect.width) * rect.height * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    glReadBuffer(GL_BACK);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(rect.x, framebufferHeight - rect.y - rect.height, rect.width, rect.height, GL_RGBA,
                 GL_UNSIGNED_BYTE, bottomUp.data());
    image.rgba.resize(bottomUp.size());
    const std::size_t row = static_cast<std::size_t>(rect.width) * 4;
    for (int y = 0; y < rect.height; ++y)
        std::copy_n(bottomUp.begin() + static_cast<std::ptrdiff_t>((rect.height - 1 - y) * row),
                    row, image.rgba.begin() + static_cast<std::ptrdiff_t>(y * row));
    return image;
}

}  // namespace obscura::native
