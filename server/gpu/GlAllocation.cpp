#include "obscura/gpu/GlAllocation.h"

#include <cstdio>

namespace obscura {
namespace {

GLint queryInt(GLenum name) {
    GLint value = 0;
    glGetIntegerv(name, &value);
    return value;
}

std::string describeSize(int w, int h, int d) {
    return d > 0 ? std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(d)
                 : std::to_string(w) + "x" + std::to_string(h);
}

}  // namespace

void clearGlErrors() {
    // glGetError returns GL_NO_ERROR once the queue is empty; the count
    // bounds the loop should a context keep reporting (a lost context).
    for (int i = 0; i < 64 && glGetError() != GL_NO_ERROR; ++i) {
    }
}

Status glAllocationStatus(const std::string& who, const std::string& what) {
    bool outOfMemory = false;
    GLenum first = GL_NO_ERROR;
    for (int i = 0; i < 64; ++i) {
        const GLenum error = glGetError();
        if (error == GL_NO_ERROR) break;
        if (first == GL_NO_ERROR) first = error;
        outOfMemory = outOfMemory || error == GL_OUT_OF_MEMORY;
    }
    if (first == GL_NO_ERROR) return {};
    if (outOfMemory) return makeError(who + ": out of GPU memory allocating " + what);
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", first);
    return makeError(who + ": GL error " + code + " allocating " + what);
}

bool glRanOutOfMemory() {
    bool outOfMemory = false;
    for (int i = 0; i < 64; ++i) {
        const GLenum error = glGetError();
        if (error == GL_NO_ERROR) break;
        outOfMemory = outOfMemory || error == GL_OUT_OF_MEMORY;
    }
    return outOfMemory;
}

Result<GlTexture> allocateTexture2D(GLenum internalFormat, int width, int height,
                                    const std::string& who) {
    const std::string what = describeSize(width, height, 0) + " texture";
    const GLint maxSize = queryInt(GL_MAX_TEXTURE_SIZE);
    if (width < 1 || height < 1 || width > maxSize || height > maxSize)
        return makeError(who + ": " + what + " outside 1.." + std::to_string(maxSize) +
                         " (GL_MAX_TEXTURE_SIZE)");
    clearGlErrors();
    GlTexture texture = createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(texture.id(), 1, internalFormat, width, height);
    if (Status s = glAllocationStatus(who, what); !s) return s.error();
    return texture;
}

Result<GlTexture> allocateTexture3D(GLenum internalFormat, glm::ivec3 dims, int levels,
                                    const std::string& who) {
    const std::string what = describeSize(dims.x, dims.y, dims.z) + " texture";
    const GLint maxSize = queryInt(GL_MAX_3D_TEXTURE_SIZE);
    if (dims.x < 1 || dims.y < 1 || dims.z < 1 || dims.x > maxSize || dims.y > maxSize ||
        dims.z > maxSize)
        return makeError(who + ": " + what + " outside 1.." + std::to_string(maxSize) +
                         " (GL_MAX_3D_TEXTURE_SIZE)");
    if (levels < 1) return makeError(who + ": " + what + " with no levels");
    clearGlErrors();
    GlTexture texture = createTexture(GL_TEXTURE_3D);
    glTextureStorage3D(texture.id(), levels, internalFormat, dims.x, dims.y, dims.z);
    if (Status s = glAllocationStatus(who, what); !s) return s.error();
    return texture;
}

void setTrilinearClampToEdge(const GlTexture& texture) {
    const GLuint id = texture.id();
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    for (const GLenum wrap : {GL_TEXTURE_WRAP_S, GL_TEXTURE_WRAP_T, GL_TEXTURE_WRAP_R})
        glTextureParameteri(id, wrap, GL_CLAMP_TO_EDGE);
}

}  // namespace obscura
