#include "obscura/gpu/GpuTimer.h"

namespace obscura {

GpuTimer::GpuTimer() : mQuery(createQuery(GL_TIME_ELAPSED)) {}

void GpuTimer::begin() {
    glBeginQuery(GL_TIME_ELAPSED, mQuery.id());
    mActive = true;
}

void GpuTimer::end() {
    if (!mActive) return;
    glEndQuery(GL_TIME_ELAPSED);
    mActive = false;
}

double GpuTimer::elapsedMs() const {
    GLuint64 ns = 0;
    glGetQueryObjectui64v(mQuery.id(), GL_QUERY_RESULT, &ns);
    return static_cast<double>(ns) * 1e-6;
}

}  // namespace obscura
