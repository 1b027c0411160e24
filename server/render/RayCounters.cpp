#include "render/RayCounters.h"

#include "render/ShaderBindings.h"

namespace obscura {

GlBuffer bindRayCounters() {
    const GLuint zero[2] = {0, 0};
    GlBuffer counters = createBuffer();
    glNamedBufferStorage(counters.id(), sizeof zero, zero, 0);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_RAY_COUNTERS, counters.id());
    return counters;
}

void readRayCounters(RenderContext& context, const GlBuffer& counters) {
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    GLuint counts[2] = {0, 0};
    glGetNamedBufferSubData(counters.id(), 0, sizeof counts, counts);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_RAY_COUNTERS, 0);
    context.setStat("rayIterations", counts[0]);
    context.setStat("rayIterationsMax", counts[1]);
}

}  // namespace obscura
