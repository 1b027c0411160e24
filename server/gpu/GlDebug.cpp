#include "obscura/gpu/GlDebug.h"

#include <GL/gl.h>
#include <GL/glext.h>
#include <spdlog/spdlog.h>

namespace obscura {
namespace {

void GLAPIENTRY onDebugMessage(GLenum /*source*/, GLenum type, GLuint id, GLenum severity,
                               GLsizei /*length*/, const GLchar* message, const void* /*user*/) {
    if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
    if (type == GL_DEBUG_TYPE_ERROR)
        spdlog::error("GL error {}: {}", id, message);
    else
        spdlog::debug("GL {}: {}", id, message);
}

}  // namespace

void installGlDebugCallback() {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(onDebugMessage, nullptr);
}

int drainGlErrors(const char* where) {
    int count = 0;
    for (GLenum error = glGetError(); error != GL_NO_ERROR && count < 16;
         error = glGetError(), ++count)
        spdlog::error("{}: GL error 0x{:04x}", where, error);
    return count;
}

}  // namespace obscura
