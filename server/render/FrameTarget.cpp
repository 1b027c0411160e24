#include "obscura/render/FrameTarget.h"

#include "obscura/util/Check.h"

namespace obscura {

void FrameTarget::resize(int width, int height) {
    OBSCURA_CHECK(width > 0 && height > 0);
    if (width == mWidth && height == mHeight && mColor) return;
    mColor = createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(mColor.id(), 1, GL_RGBA8, width, height);
    glTextureParameteri(mColor.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(mColor.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    mFramebuffer = createFramebuffer();
    glNamedFramebufferTexture(mFramebuffer.id(), GL_COLOR_ATTACHMENT0, mColor.id(), 0);
    OBSCURA_CHECK_EQ(glCheckNamedFramebufferStatus(mFramebuffer.id(), GL_FRAMEBUFFER),
                     static_cast<GLenum>(GL_FRAMEBUFFER_COMPLETE));
    mWidth = width;
    mHeight = height;
}

void FrameTarget::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, mFramebuffer.id());
    glViewport(0, 0, mWidth, mHeight);
}

}  // namespace obscura
